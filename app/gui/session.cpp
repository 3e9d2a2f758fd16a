#include "session.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "compose.h"
#include "headmotion/error.h"
#include "headmotion/retrain.h"
#include "headmotion/table.h"

namespace headmotion::gui {
namespace fs = std::filesystem;

namespace {

constexpr double kMetricRate = 100.0;  // the tracks' frame rate
constexpr double kJawRate = 100.0;

Eigen::MatrixXd asMatrix(const render::MotionClip& clip, long frames) {
    Eigen::MatrixXd m(3, frames);
    for (long i = 0; i < frames; ++i)
        for (int a = 0; a < 3; ++a) m(a, i) = clip.rotvecs[std::size_t(i)][a];
    return m;
}

// The audio file config.json names, resolved against the folder; "" when it names none.
std::string audioFromConfig(const std::string& dir) {
    const fs::path config = fs::path(dir) / "config.json";
    if (!fs::exists(config)) return "";
    std::ifstream in(config);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) failInput(config.string(), "", "not valid JSON");
    std::string audio;
    if (j.contains("audio") && j["audio"].is_string()) audio = j["audio"].get<std::string>();
    else if (j.contains("takes") && j["takes"].is_array() && !j["takes"].empty() && j["takes"][0].is_object() &&
             j["takes"][0].contains("audio") && j["takes"][0]["audio"].is_string())
        audio = j["takes"][0]["audio"].get<std::string>();
    if (audio.empty()) return "";
    const fs::path p(audio);
    return p.is_absolute() ? audio : (fs::path(dir) / p).string();
}

}  // namespace

float Session::jawAt(double t) const {
    if (jaw.empty()) return 0.0f;
    const long i = std::clamp(long(std::lround(t * kJawRate)), 0L, long(jaw.size()) - 1);
    return jaw[std::size_t(i)];
}

void addMotion(Session& session, const std::string& name, const std::string& path) {
    SystemTrack track;
    track.clip = render::readMotionClip(name, path);
    if (session.systems.empty()) {
        const Table table = readCsv(path);
        const auto col = std::find(table.columns.begin(), table.columns.end(), "speaking");
        session.speaking.assign(track.clip.times.size(), 1);
        if (col != table.columns.end()) {
            const long c = long(col - table.columns.begin());
            for (Eigen::Index i = 0; i < table.rows.rows() && std::size_t(i) < session.speaking.size(); ++i)
                session.speaking[std::size_t(i)] = table.rows(i, c) != 0 ? 1 : 0;
        }
        session.start = track.clip.times.front();
        session.end = track.clip.end();
    }
    session.systems.push_back(std::move(track));
}

void setAudio(Session& session, const std::string& path) {
    session.audio = loadSpeech(path);
    const long frames = std::max(1L, long(std::ceil(session.audio.analysis.duration() * kJawRate)));
    session.jaw = render::jawFromAudio(session.audio.analysis, kJawRate, frames);
    if (session.systems.empty()) {
        session.start = 0;
        session.end = session.audio.original.duration();
    }
}

Session loadExperiment(const std::string& dir, const std::string& audioPath, const std::string& split) {
    Session s;
    s.folder = dir;
    const fs::path truth = fs::path(dir) / ("groundtruth_" + split + ".csv");
    if (!fs::exists(truth)) failInput(truth.string(), "", "missing: not a finished experiment folder");
    addMotion(s, "groundtruth", truth.string());
    std::vector<fs::path> predictions;
    const fs::path predDir = fs::path(dir) / "predictions";
    const std::string suffix = "_" + split + ".csv";
    if (fs::is_directory(predDir))
        for (const auto& e : fs::directory_iterator(predDir)) {
            const std::string n = e.path().filename().string();
            if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) predictions.push_back(e.path());
        }
    std::sort(predictions.begin(), predictions.end());
    for (const fs::path& p : predictions) {
        const std::string n = p.filename().string();
        addMotion(s, n.substr(0, n.size() - suffix.size()), p.string());
    }
    std::string audio = audioFromConfig(dir);
    if (audio.empty()) {
        // The take the shown split starts in, as config.json "takes" or log.txt name it.
        try {
            const std::vector<std::string> takes = experimentTakeAudio(dir);
            const Table t = readCsv(truth.string());
            const auto col = std::find(t.columns.begin(), t.columns.end(), "take");
            const double k = col != t.columns.end() && t.rows.rows() > 0 ? t.rows(0, long(col - t.columns.begin())) : 0.0;
            if (k >= 0 && k < double(takes.size()) && fs::exists(takes[std::size_t(k)])) audio = takes[std::size_t(k)];
        } catch (const InputError&) {
            // Neither names the audio: --audio, or none.
        }
    }
    if (audio.empty()) audio = audioPath;
    if (!audio.empty()) setAudio(s, audio);
    computeMetrics(s);
    return s;
}

void computeMetrics(Session& session) {
    if (session.systems.empty()) return;
    const SystemTrack& ref = session.systems.front();
    for (SystemTrack& sys : session.systems) {
        const long frames = long(std::min({sys.clip.rotvecs.size(), ref.clip.rotvecs.size(), session.speaking.size()}));
        sys.ccaTimes.clear();
        sys.ccaScores.clear();
        sys.ccaMean = std::nan("");
        if (frames < 2) continue;
        const FrameMask mask(session.speaking.begin(), session.speaking.begin() + frames);
        const Eigen::MatrixXd x = asMatrix(sys.clip, frames), y = asMatrix(ref.clip, frames);
        sys.sd = sd(x, mask, kMetricRate);
        MetricOptions o;
        o.window = int(std::min<long>(300, frames));
        o.hop = 50;
        o.bootstrap = 1;
        try {
            const LocalCcaSummary l = localCcaSummary(x, y, mask, o);
            sys.ccaMean = l.mean;
            for (std::size_t w = 0; w < l.windowScores.size(); ++w) {
                sys.ccaTimes.push_back(sys.clip.times[std::size_t(l.windowStarts[w])] + 0.5 * o.window / kMetricRate);
                sys.ccaScores.push_back(l.windowScores[w]);
            }
        } catch (const InputError&) {
            // Too few speaking frames for a window: no curve for this system.
        }
    }
}

}  // namespace headmotion::gui
