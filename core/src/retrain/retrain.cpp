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
#include "headmotion/seed.h"
#include "headmotion/table.h"

namespace headmotion {

namespace fs = std::filesystem;

namespace {

double metric(const nn::EpochReport& r, const std::string& name) {
    for (const auto& [k, v] : r.metrics)
        if (k == name) return v;
    return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

RetrainData loadRetrainData(const ExperimentFolder& folder, const std::vector<std::string>& audioOverride) {
    RetrainData data;
    for (std::size_t k = 0; k < folder.takes.size(); ++k)
        data.audio.push_back(k < audioOverride.size() && !audioOverride[k].empty() ? audioOverride[k] : folder.takes[k].audio);
    for (int s = 0; s < kSplitCount; ++s) {
        if (!folder.hasSplit(s)) continue;
        const MotionCsv truth = folder.truth(s);
        Eigen::Index row = 0;
        for (const ExperimentPiece& piece : folder.pieces) {
            if (piece.split != s) continue;
            RetrainPiece p;
            p.take = piece.take;
            p.split = s;
            p.start = piece.start;
            p.motion = truth.rotvec.middleCols(row, piece.frames).cast<float>();
            p.speaking.assign(truth.speaking.begin() + row, truth.speaking.begin() + row + piece.frames);
            row += piece.frames;
            data.pieces.push_back(std::move(p));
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
    const EmbedderTraining et = trainEmbedder(embedder, views(0, nullptr), views(1, nullptr), cc, seedFor(config_.seed, uint64_t(key(alpha, epochs))), h,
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
    const RegressorTraining rt = trainRegressor(regressor, views(0, &w), views(1, &w), rc, seedFor(config_.seed, uint64_t(key(alpha, epochs) + 1)), h,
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
