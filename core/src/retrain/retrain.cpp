// Retrainer: warm-started CCCAE + regressor retraining per alpha, cached (retrain.h).
#include "headmotion/retrain.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/table.h"

namespace headmotion {

namespace fs = std::filesystem;

namespace {

const char* const kSplitNames[3] = {"train", "valid", "test"};

std::string resolve(const std::string& dir, const std::string& path) {
    if (path.empty() || fs::path(path).is_absolute() || fs::exists(path)) return path;
    return (fs::path(dir) / path).string();
}

std::vector<std::string> audioFromConfig(const fs::path& config) {
    std::vector<std::string> out;
    std::ifstream in(config);
    if (!in) return out;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) failInput(config.string(), "", "not valid JSON");
    // "data": {"takes": [...]} as runExperiment records it, or a top-level "takes".
    const nlohmann::json* takes = nullptr;
    if (j.contains("data") && j["data"].is_object() && j["data"].contains("takes") && j["data"]["takes"].is_array()) takes = &j["data"]["takes"];
    else if (j.contains("takes") && j["takes"].is_array()) takes = &j["takes"];
    if (!takes) return out;
    for (std::size_t i = 0; i < takes->size(); ++i) {
        const auto& t = (*takes)[i];
        if (t.is_string()) out.push_back(t.get<std::string>());
        else if (t.is_object() && t.contains("audio") && t["audio"].is_string()) out.push_back(t["audio"].get<std::string>());
        else failInput(config.string(), "key takes[" + std::to_string(i) + "]", "expected a path or {\"audio\": path, ...}");
    }
    return out;
}

// "take K: AUDIO + MOTION: audio 68.83 s, ..." as runExperiment logs each take.
std::vector<std::string> audioFromLog(const fs::path& log) {
    std::vector<std::string> out;
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("take ", 0) != 0) continue;
        const std::size_t colon = line.find(": ", 5), plus = line.find(" + ");
        if (colon == std::string::npos || plus == std::string::npos || plus < colon) continue;
        char* end = nullptr;
        const long k = std::strtol(line.c_str() + 5, &end, 10);
        if (end != line.c_str() + colon || k < 0 || k > 100000) continue;
        if (out.size() <= std::size_t(k)) out.resize(std::size_t(k) + 1);
        out[std::size_t(k)] = line.substr(colon + 2, plus - colon - 2);
    }
    for (const auto& a : out)
        if (a.empty()) return {};  // a gap: not a log we understand
    return out;
}

long column(const Table& t, const std::string& name) {
    for (std::size_t c = 0; c < t.columns.size(); ++c)
        if (t.columns[c] == name) return long(c);
    return -1;
}

uint64_t seedFor(uint64_t base, long tag) {
    uint64_t z = base * 0x9E3779B97F4A7C15ull + uint64_t(tag) * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    return z ^ (z >> 31);
}

double metric(const nn::EpochReport& r, const std::string& name) {
    for (const auto& [k, v] : r.metrics)
        if (k == name) return v;
    return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

int splitIndex(const std::string& split) {
    for (int s = 0; s < 3; ++s)
        if (split == kSplitNames[s]) return s;
    throw std::invalid_argument("split '" + split + "': expected train, valid or test");
}

std::vector<std::string> experimentTakeAudio(const std::string& dir) {
    const fs::path config = fs::path(dir) / "config.json", log = fs::path(dir) / "log.txt";
    std::vector<std::string> audio = audioFromConfig(config);
    if (audio.empty()) audio = audioFromLog(log);
    if (audio.empty())
        failInput(config.string(), "key takes", "names no take audio (and " + log.string() + " has no \"take K: AUDIO + MOTION\" lines)");
    for (auto& a : audio) a = resolve(dir, a);
    return audio;
}

RetrainData loadRetrainData(const std::string& dir, const std::vector<std::string>& audioOverride) {
    RetrainData data;
    data.audio = audioOverride.empty() ? experimentTakeAudio(dir) : audioOverride;
    // Pieces from the ground truth files, in split order.
    std::map<int, Eigen::Index> used;  // take → frames taken by earlier splits
    for (int s = 0; s < 3; ++s) {
        const fs::path file = fs::path(dir) / ("groundtruth_" + std::string(kSplitNames[s]) + ".csv");
        if (!fs::exists(file)) {
            if (s == 1) continue;  // the validation split may be empty
            failInput(file.string(), "", "missing: not a finished experiment folder");
        }
        const Table t = readCsv(file.string());
        const long rx = column(t, "rx"), ry = column(t, "ry"), rz = column(t, "rz"), sp = column(t, "speaking"), tk = column(t, "take");
        if (rx < 0 || ry < 0 || rz < 0 || sp < 0) failInput(file.string(), atLine(1), "expected columns rx, ry, rz, speaking");
        for (Eigen::Index i = 0; i < t.rows.rows();) {
            const double takeValue = tk >= 0 ? t.rows(i, tk) : 0.0;
            if (!(takeValue >= 0 && takeValue < double(data.audio.size())) || takeValue != std::floor(takeValue))
                failInput(file.string(), atLine(long(i) + 2), "take " + std::to_string(takeValue) + " has no audio (" +
                                                                  std::to_string(data.audio.size()) + " take(s) known)");
            Eigen::Index j = i;
            while (j < t.rows.rows() && (tk < 0 || t.rows(j, tk) == takeValue)) ++j;
            RetrainPiece p;
            p.take = int(takeValue);
            p.split = s;
            p.start = used[p.take];
            p.motion.resize(3, j - i);
            p.speaking.resize(std::size_t(j - i));
            for (Eigen::Index r = i; r < j; ++r) {
                p.motion.col(r - i) << float(t.rows(r, rx)), float(t.rows(r, ry)), float(t.rows(r, rz));
                p.speaking[std::size_t(r - i)] = t.rows(r, sp) != 0 ? 1 : 0;
            }
            if (!p.motion.allFinite()) failInput(file.string(), atLine(long(i) + 2), "non-finite rotation in rows " + std::to_string(i + 2) + "..");
            used[p.take] += j - i;
            data.pieces.push_back(std::move(p));
            i = j;
        }
    }
    // The waveform frames of each piece from its take's audio.
    for (std::size_t k = 0; k < data.audio.size(); ++k) {
        bool needed = false;
        for (const auto& p : data.pieces) needed |= p.take == int(k);
        if (!needed) continue;
        const Eigen::MatrixXf wave = waveformFrames(loadSpeech(data.audio[k]).analysis);
        for (auto& p : data.pieces) {
            if (p.take != int(k)) continue;
            const Eigen::Index n = p.motion.cols();
            if (p.start + n > wave.cols())
                failInput(data.audio[k], "", "has " + std::to_string(wave.cols()) + " frames, the experiment used " +
                                                 std::to_string(p.start + n) + ": not the take's audio");
            p.waveform = wave.middleCols(p.start, n);
        }
    }
    return data;
}

long Retrainer::key(double alpha, int epochs) { return long(std::llround(alpha * 1000.0)) * 100000 + epochs; }

Retrainer::Retrainer(ModelSet models, RetrainData data, ExperimentConfig config, const std::string& split)
    : models_(std::move(models)), data_(std::move(data)), config_(std::move(config)), split_(splitIndex(split)) {
    if (!models_.embedders.count("cccae") || !models_.regressors.count("cccae"))
        throw std::invalid_argument("retrain: the models need cccae.hmm and regression_cccae.hmm");
    RetrainResult loaded;
    loaded.embedder = models_.embedders.at("cccae");
    loaded.regressor = models_.regressors.at("cccae");
    loaded.alpha = loadedAlpha_ = loaded.embedder.alpha;
    loaded.epochs = 0;
    loaded.predictions = predict(loaded.embedder, loaded.regressor, nn::resolveThreads(config_.threads));
    auto [it, inserted] = cache_.emplace(key(loadedAlpha_, 0), std::move(loaded));
    last_ = &it->second;
}

std::size_t Retrainer::cacheSize() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return cache_.size();
}

const RetrainResult* Retrainer::cached(double alpha, int epochs) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(key(alpha, epochs));
    if (it == cache_.end() && key(alpha, 0) == key(loadedAlpha_, 0)) it = cache_.find(key(loadedAlpha_, 0));
    return it == cache_.end() ? nullptr : &it->second;
}

std::map<std::string, Eigen::MatrixXf> Retrainer::predict(const WaveformEmbedder& e, const ContextRegressor& r, int threads) const {
    Eigen::Index n = 0;
    for (const auto& p : data_.pieces)
        if (p.split == split_) n += p.motion.cols();
    Eigen::MatrixXf raw(3, n), filtered(3, n);
    Eigen::Index j = 0;
    for (const auto& p : data_.pieces) {
        if (p.split != split_) continue;
        const Eigen::MatrixXf m = r.predict(e.embed(p.waveform, threads), threads);
        raw.middleCols(j, m.cols()) = m;
        if (models_.hasPostfilter) filtered.middleCols(j, m.cols()) = models_.postfilter.apply(m, threads);
        j += m.cols();
    }
    std::map<std::string, Eigen::MatrixXf> out{{"cccae", raw}};
    if (models_.hasPostfilter) out["cccae_pf"] = filtered;
    return out;
}

RetrainResult Retrainer::retrain(double alpha, int epochs, const RetrainHooks& hooks) {
    if (!(alpha >= 0) || !std::isfinite(alpha)) throw std::invalid_argument("retrain: alpha must be a number >= 0");
    if (epochs < 1 || epochs > 10000) throw std::invalid_argument("retrain: epochs must be 1..10000");
    if (const RetrainResult* c = cached(alpha, epochs)) {
        RetrainResult r = *c;
        r.fromCache = true;
        return r;
    }
    const RetrainResult& from = *last_;
    RetrainResult result;
    result.alpha = alpha;
    result.epochs = epochs;
    const int threads = nn::resolveThreads(hooks.threads);
    auto views = [&](int split, const std::vector<Eigen::MatrixXf>* features) {
        std::vector<SequenceView> v;
        for (std::size_t i = 0; i < data_.pieces.size(); ++i) {
            const RetrainPiece& p = data_.pieces[i];
            if (p.split == split) v.push_back({features ? &(*features)[i] : &p.waveform, &p.motion, &p.speaking});
        }
        return v;
    };
    auto report = [&](const std::string& stage, const nn::EpochReport& r, std::map<std::string, Eigen::MatrixXf> predictions) {
        if (!hooks.onSnapshot) return;
        RetrainSnapshot s;
        s.alpha = alpha;
        s.epochs = epochs;
        s.stage = stage;
        s.epoch = r.epoch;
        s.maxEpochs = r.maxEpochs;
        s.trainLoss = r.trainLoss;
        s.cca = metric(r, "cca");
        s.predictions = std::move(predictions);
        hooks.onSnapshot(s);
    };

    // (A) the CCCAE, fine-tuned from the current weights on the new objective.
    CccaeConfig cc = config_.cccae;
    cc.alpha = alpha;
    cc.train.epochs = epochs;
    cc.train.pretrainEpochs = 0;
    WaveformEmbedder embedder;
    embedder.name = "cccae";
    embedder.alpha = alpha;
    TrainHooks h;
    h.threads = threads;
    h.cancel = hooks.cancel;
    h.onEpoch = [&](const nn::EpochReport& r) { report("CCCAE", r, {}); };
    const EmbedderTraining et = trainEmbedder(embedder, views(0, nullptr), views(1, nullptr), cc, seedFor(config_.seed, key(alpha, epochs)), h,
                                              &from.embedder);
    if (et.fineTuning.cancelled) {
        result.cancelled = true;
        return result;
    }

    // (B) the regressor on the new W_CCCAE, from its current weights.
    std::vector<Eigen::MatrixXf> w(data_.pieces.size());
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = embedder.embed(data_.pieces[i].waveform, threads);
    RegressionConfig rc = config_.regression;
    rc.train.epochs = epochs;
    rc.train.pretrainEpochs = 0;
    ContextRegressor regressor = from.regressor;
    h.onEpoch = [&](const nn::EpochReport& r) {
        if (hooks.onSnapshot) report("regression", r, predict(embedder, regressor, threads));
    };
    const RegressorTraining rt = trainRegressor(regressor, views(0, &w), views(1, &w), rc, seedFor(config_.seed, key(alpha, epochs) + 1), h,
                                                "M_cccae", config_.metrics);
    if (rt.fineTuning.cancelled) {
        result.cancelled = true;
        return result;
    }
    result.predictions = predict(embedder, regressor, threads);
    result.embedder = std::move(embedder);
    result.regressor = std::move(regressor);
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.insert_or_assign(key(alpha, epochs), result).first;
    last_ = &it->second;
    return result;
}

}  // namespace headmotion
