// The experiment folder (experiment_dir.h).
#include "headmotion/experiment_dir.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "headmotion/error.h"
#include "headmotion/frame_rate.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion {

namespace fs = std::filesystem;

double ExperimentPiece::startSeconds() const { return double(start) / kFrameRate; }
double ExperimentPiece::endSeconds() const { return double(start + frames) / kFrameRate; }

// ---- paths --------------------------------------------------------------------------------------

std::string ExperimentPaths::config() const { return dir + "/config.json"; }
std::string ExperimentPaths::log() const { return dir + "/log.txt"; }
std::string ExperimentPaths::truth(int split) const { return dir + "/groundtruth_" + splitName(split) + ".csv"; }
std::string ExperimentPaths::predictionsDir() const { return dir + "/predictions"; }
std::string ExperimentPaths::prediction(const std::string& system, int split) const {
    return predictionsDir() + "/" + system + "_" + splitName(split) + ".csv";
}
std::string ExperimentPaths::table1() const { return dir + "/table1.csv"; }
std::string ExperimentPaths::table2() const { return dir + "/table2.csv"; }
std::string ExperimentPaths::sd() const { return dir + "/sd.csv"; }
std::string ExperimentPaths::chance() const { return dir + "/chance.csv"; }
std::string ExperimentPaths::lag() const { return dir + "/lag.csv"; }
std::string ExperimentPaths::report() const { return dir + "/report.md"; }
std::string ExperimentPaths::figuresDir() const { return dir + "/figures"; }
std::string ExperimentPaths::models() const { return dir + "/models"; }
std::string ExperimentPaths::alphaRoot() const { return dir + "/alpha"; }
std::string ExperimentPaths::alphaDir(double alpha) const { return alphaRoot() + "/" + alphaText(alpha); }
std::string ExperimentPaths::alphaSweep() const { return dir + "/alpha_sweep.csv"; }
std::string ExperimentPaths::alphaSweepLog() const { return dir + "/alpha_sweep_log.txt"; }

std::string alphaText(double alpha) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", double(std::llround(alpha * 1000.0)) / 1000.0);
    std::string s = buf;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
}

// ---- the record ---------------------------------------------------------------------------------

std::vector<int> ExperimentRecord::takesIn(int split) const {
    std::vector<int> out;
    for (const auto& p : pieces)
        if (p.split == split && std::find(out.begin(), out.end(), p.take) == out.end()) out.push_back(p.take);
    return out;
}

bool ExperimentRecord::hasSplit(int split) const {
    return std::any_of(pieces.begin(), pieces.end(), [&](const ExperimentPiece& p) { return p.split == split; });
}

Eigen::Index ExperimentRecord::frames(int split) const {
    Eigen::Index n = 0;
    for (const auto& p : pieces)
        if (p.split == split) n += p.frames;
    return n;
}

namespace {
// The rows of `split` (in its CSV's order) whose piece `keep` accepts.
template <class Keep>
std::vector<Eigen::Index> rowsWhere(const std::vector<ExperimentPiece>& pieces, int split, Keep keep) {
    std::vector<Eigen::Index> rows;
    Eigen::Index j = 0;
    for (const auto& p : pieces)
        if (p.split == split)
            for (Eigen::Index i = 0; i < p.frames; ++i, ++j)
                if (keep(p)) rows.push_back(j);
    return rows;
}
}  // namespace

std::vector<Eigen::Index> ExperimentRecord::rowsOf(int split, int take) const {
    return rowsWhere(pieces, split, [take](const ExperimentPiece& p) { return p.take == take; });
}

std::vector<int> ExperimentRecord::foldsIn(int split) const {
    std::vector<int> out;
    for (const auto& p : pieces)
        if (p.split == split && p.fold > 0 && std::find(out.begin(), out.end(), p.fold) == out.end()) out.push_back(p.fold);
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<Eigen::Index> ExperimentRecord::rowsOfFold(int split, int fold) const {
    return rowsWhere(pieces, split, [fold](const ExperimentPiece& p) { return p.fold == fold; });
}

std::string foldFolder(const std::string& dir, int fold) { return dir + "/folds/fold" + std::to_string(fold); }

std::string pooledFolderOf(const std::string& foldDir) {
    const fs::path here = fs::path(foldDir).lexically_normal();
    const fs::path dir = (here.has_filename() ? here : here.parent_path());
    const std::string name = dir.filename().string();
    if (name.rfind("fold", 0) != 0 || name.size() == 4 || name.find_first_not_of("0123456789", 4) != std::string::npos) return "";
    if (dir.parent_path().filename() != "folds") return "";
    const fs::path pooled = dir.parent_path().parent_path();
    std::error_code ec;
    return fs::exists(pooled / "config.json", ec) ? pooled.string() : "";
}

namespace {

// `tmp` into place as `out`, an existing `out` moved to `aside` first and removed once `tmp` is
// there (put back if that fails).
void replaceWith(const std::string& tmp, const fs::path& out, const std::string& aside) {
    std::error_code ec;
    const bool existed = fs::exists(out, ec);
    if (existed) {
        fs::remove_all(aside, ec);
        fs::rename(out, aside, ec);
        if (ec) failInput(out.string(), "", "cannot move the earlier results aside: " + ec.message());
    }
    fs::rename(tmp, out, ec);
    if (ec) {
        std::error_code ec2;
        if (existed) fs::rename(aside, out, ec2);
        failInput(out.string(), "", "cannot move the results into place: " + ec.message());
    }
    if (existed) fs::remove_all(aside, ec);
}

// Keep's publish(): every entry of `from` into `to`, folders merged into their namesakes.
void mergeInto(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(from, ec)) entries.push_back(e.path());
    if (ec) failInput(from.string(), "", "cannot be listed: " + ec.message());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& e : entries) {
        const fs::path target = to / e.filename();
        if (fs::is_directory(e) && fs::is_directory(target)) {
            mergeInto(e, target);
            continue;
        }
        fs::rename(e, target, ec);
        if (ec) failInput(target.string(), "", "cannot move the result into place: " + ec.message());
    }
}

std::atomic<int> keepStagings{0};

}  // namespace

void publishFolder(const std::string& tmp, const std::string& target) {
    const fs::path out = fs::absolute(target).lexically_normal();
    replaceWith(tmp, out, out.string() + ".old-" + std::to_string(::getpid()));
}

StagedFolder::StagedFolder(const std::string& out, Staging staging) : out_(out), staging_(staging) {
    const fs::path target = fs::absolute(out).lexically_normal();
    std::error_code ec;
    if (staging == Staging::Keep) {
        if (!fs::is_directory(target, ec)) failInput(out, "", "not a folder");
        // Inside `out`: the run needs no more than `out` writable, and a name starting with '.'
        // is no reader's.
        tmp_ = (target / (".tmp-keep-" + std::to_string(::getpid()) + "-" + std::to_string(keepStagings++))).string();
    } else {
        for (fs::path p = target.parent_path(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
            createdParent_ = p.string();
            if (p == p.parent_path()) break;
        }
        if (target.has_parent_path()) ensureDirectory(target.parent_path().string());
        tmp_ = target.string() + ".tmp-" + std::to_string(::getpid());
    }
    fs::remove_all(tmp_, ec);
    ensureDirectory(tmp_);
}

StagedFolder::~StagedFolder() {
    if (published_) return;
    std::error_code ec;
    fs::remove_all(tmp_, ec);
    if (!createdParent_.empty()) fs::remove_all(createdParent_, ec);
}

void StagedFolder::publish() {
    if (staging_ == Staging::Keep) {
        mergeInto(tmp_, fs::absolute(out_).lexically_normal());
        std::error_code ec;
        fs::remove_all(tmp_, ec);
    } else {
        publishFolder(tmp_, out_);
    }
    published_ = true;
}

void StagedFolder::publish(const std::string& entry) {
    if (staging_ != Staging::Keep) throw std::logic_error("StagedFolder::publish(entry) needs Staging::Keep");
    const fs::path from = fs::path(tmp_) / entry, to = fs::absolute(fs::path(out_) / entry).lexically_normal();
    ensureDirectory(to.parent_path().string());
    // Aside under a name starting with '.', which no reader of the folder takes for a result.
    replaceWith(from.string(), to, (to.parent_path() / ("." + to.filename().string() + ".old-" + std::to_string(::getpid()))).string());
}

std::string recordJson(const ExperimentRecord& r) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(configJson(r.config));
    nlohmann::ordered_json data;
    data["command_line"] = r.commandLine;
    data["split"] = r.split;
    data["takes"] = nlohmann::ordered_json::array();
    for (const auto& t : r.takes) data["takes"].push_back({{"audio", t.audio}, {"motion", t.motion}, {"segments", t.segments}});
    data["pieces"] = nlohmann::ordered_json::array();
    for (const auto& p : r.pieces) {
        data["pieces"].push_back({{"split", splitName(p.split)},
                                  {"take", p.take},
                                  {"start_frame", p.start},
                                  {"frames", p.frames},
                                  {"start", p.startSeconds()},
                                  {"end", p.endSeconds()}});
        if (p.fold > 0) data["pieces"].back()["fold"] = p.fold;
    }
    j["data"] = data;
    return j.dump(2) + "\n";
}

namespace {

// A path as recorded: absolute, or relative to the folder (a folder moved with its inputs).
std::string resolve(const std::string& dir, const std::string& path) {
    if (path.empty() || fs::path(path).is_absolute()) return path;
    const fs::path beside = fs::path(dir) / path;
    return fs::exists(beside) ? beside.string() : path;
}

ExperimentRecord parseRecord(const std::string& dir, const std::string& file) {
    const std::string text = readTextFile(file);
    ExperimentRecord r;
    r.config = parseConfig(text, file);
    const nlohmann::json j = nlohmann::json::parse(text);  // parseConfig has checked it
    const auto bad = [&](const std::string& key, const std::string& what) { failInput(file, "key " + key, what); };
    if (!j.contains("data") || !j["data"].is_object())
        bad("data", "missing: the folder does not record its takes and pieces (written by an older headmotion); run the experiment again");
    const auto& data = j["data"];
    if (data.contains("command_line") && data["command_line"].is_string()) r.commandLine = data["command_line"];
    if (data.contains("split") && data["split"].is_string()) r.split = data["split"];
    if (!data.contains("takes") || !data["takes"].is_array() || data["takes"].empty()) bad("data.takes", "missing or empty");
    for (std::size_t k = 0; k < data["takes"].size(); ++k) {
        const auto& t = data["takes"][k];
        const std::string key = "data.takes[" + std::to_string(k) + "]";
        if (!t.is_object() || !t.contains("audio") || !t["audio"].is_string() || !t.contains("motion") || !t["motion"].is_string())
            bad(key, "expected {\"audio\": path, \"motion\": path, ...}");
        TakeSpec s;
        s.audio = resolve(dir, t["audio"]);
        s.motion = resolve(dir, t["motion"]);
        if (t.contains("segments") && t["segments"].is_string()) s.segments = resolve(dir, t["segments"]);
        r.takes.push_back(s);
    }
    if (!data.contains("pieces") || !data["pieces"].is_array() || data["pieces"].empty()) bad("data.pieces", "missing or empty");
    for (std::size_t i = 0; i < data["pieces"].size(); ++i) {
        const auto& p = data["pieces"][i];
        const std::string key = "data.pieces[" + std::to_string(i) + "]";
        if (!p.is_object() || !p.contains("split") || !p["split"].is_string() || !p.contains("take") || !p["take"].is_number_integer())
            bad(key, "expected {\"split\": name, \"take\": index, ...}");
        ExperimentPiece x;
        try {
            x.split = splitIndex(p["split"]);
        } catch (const UsageError& e) {
            bad(key + ".split", e.what());
        }
        x.take = p["take"];
        if (x.take < 0 || x.take >= int(r.takes.size())) bad(key + ".take", "take " + std::to_string(x.take) + " is not in data.takes");
        if (p.contains("start_frame") && p["start_frame"].is_number_integer() && p.contains("frames") && p["frames"].is_number_integer()) {
            x.start = p["start_frame"];
            x.frames = p["frames"];
        } else if (p.contains("start") && p["start"].is_number() && p.contains("end") && p["end"].is_number()) {
            // Version 1 folders written before start_frame/frames were recorded: seconds on the 100 Hz grid.
            x.start = Eigen::Index(std::llround(p["start"].get<double>() * kFrameRate));
            x.frames = Eigen::Index(std::llround(p["end"].get<double>() * kFrameRate)) - x.start;
        } else {
            bad(key, "has neither start_frame/frames nor start/end");
        }
        if (x.start < 0 || x.frames <= 0 || x.frames > 100000000) bad(key, "not a stretch of a take");
        if (p.contains("fold")) {
            if (!p["fold"].is_number_integer() || p["fold"].get<long>() < 1 || p["fold"].get<long>() > 1000) bad(key + ".fold", "not a fold number (1..1000)");
            x.fold = p["fold"];
        }
        r.pieces.push_back(x);
    }
    std::stable_sort(r.pieces.begin(), r.pieces.end(), [](const ExperimentPiece& a, const ExperimentPiece& b) { return a.split < b.split; });
    return r;
}

}  // namespace

ExperimentFolder openExperimentFolder(const std::string& dir) {
    ExperimentFolder f;
    f.paths.dir = dir;
    std::error_code ec;
    if (!fs::exists(dir, ec)) failInput(dir, "", "no such folder (headmotion experiment --out DIR writes one)");
    if (!fs::is_directory(dir, ec)) failInput(dir, "", "not a folder (headmotion experiment --out DIR writes one)");
    if (!fs::exists(f.paths.config(), ec)) failInput(f.paths.config(), "", "missing: not an experiment folder (headmotion experiment --out DIR writes it)");
    static_cast<ExperimentRecord&>(f) = parseRecord(dir, f.paths.config());
    for (int s = 0; s < kSplitCount; ++s)
        if (f.hasSplit(s) && !fs::exists(f.paths.truth(s), ec)) failInput(f.paths.truth(s), "", "missing: the experiment did not finish");
    return f;
}

namespace {

// Checks a split's CSV against the pieces and puts each row at its take-local time.
MotionTrack placed(const ExperimentFolder& f, MotionTrack m, int split, const std::string& path) {
    const Eigen::Index want = f.frames(split);
    if (m.frames() != want)
        failInput(path, "", "has " + std::to_string(m.frames()) + " rows; config.json's pieces of the " + splitName(split) + " split have " +
                                std::to_string(want) + " frames");
    Eigen::Index row = 0;
    for (const auto& p : f.pieces) {
        if (p.split != split) continue;
        for (Eigen::Index i = 0; i < p.frames; ++i, ++row) {
            if (m.hasTake && m.take[std::size_t(row)] != p.take)
                failInput(path, atLine(long(row) + 2), "take " + std::to_string(m.take[std::size_t(row)]) + ", but config.json's piece here is take " +
                                                           std::to_string(p.take));
            m.take[std::size_t(row)] = p.take;
            m.time[std::size_t(row)] = double(p.start + i) / kFrameRate;
        }
    }
    m.hasTake = true;
    return m;
}

}  // namespace

MotionTrack ExperimentFolder::truth(int split) const {
    const std::string path = paths.truth(split);
    if (!hasSplit(split)) failInput(path, "", std::string("the experiment has no ") + splitName(split) + " split");
    return placed(*this, readMotionCsv(path), split, path);
}

MotionTrack ExperimentFolder::prediction(const std::string& system, int split) const {
    const std::string path = paths.prediction(system, split);
    std::error_code ec;
    if (!fs::exists(path, ec)) failInput(path, "", "missing: the experiment has no " + std::string(splitName(split)) + " predictions of '" + system + "'");
    MotionTrack m = placed(*this, readMotionCsv(path), split, path);
    // Predictions carry the ground truth's speaking mask (the frames that are scored).
    if (!m.hasSpeaking) m.speaking = truth(split).speaking;
    return m;
}

std::vector<std::string> ExperimentFolder::predictedSystems(int split) const {
    std::vector<std::string> found, out;
    std::error_code ec;
    const std::string suffix = std::string("_") + splitName(split) + ".csv";
    if (fs::is_directory(paths.predictionsDir(), ec))
        for (const auto& e : fs::directory_iterator(paths.predictionsDir(), ec)) {
            const std::string n = e.path().filename().string();
            if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
                found.push_back(n.substr(0, n.size() - suffix.size()));
        }
    for (const SystemInfo& s : systemRegistry())
        if (std::find(found.begin(), found.end(), s.id) != found.end()) out.push_back(s.id);
    std::sort(found.begin(), found.end());
    for (const auto& s : found)
        if (!findSystem(s)) out.push_back(s);
    return out;
}

std::vector<Table2Row> ExperimentFolder::table2() const {
    const TextTable t = readTextCsv(paths.table2());
    const char* need[] = {"system", "split", "nmse", "local_cca", "global_cca", "ci_low", "ci_high", "p_value", "windows"};
    for (const char* c : need)
        if (t.column(c) < 0) failInput(paths.table2(), atLine(1), std::string("no '") + c + "' column");
    const long ct = t.column("take");
    std::vector<Table2Row> rows;
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
        const auto& f = t.rows[i];
        auto num = [&](const char* name) {
            const long c = t.column(name);
            const std::string& s = f[std::size_t(c)];
            if (s == "nan") return std::nan("");
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            if (s.empty() || *end != '\0') failInput(paths.table2(), atField(t.lines[i], c + 1), std::string(name) + " is not a number");
            return v;
        };
        Table2Row r;
        r.system = f[std::size_t(t.column("system"))];
        r.split = f[std::size_t(t.column("split"))];
        r.take = ct >= 0 && !f[std::size_t(ct)].empty() ? int(num("take")) : -1;
        r.nmse = num("nmse");
        r.localCca = num("local_cca");
        r.globalCca = num("global_cca");
        r.low = num("ci_low");
        r.high = num("ci_high");
        r.pValue = num("p_value");
        r.windows = int(num("windows"));
        rows.push_back(r);
    }
    return rows;
}

}  // namespace headmotion
