// The experiment's stages: load, mask, cut, features, training (pipeline.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/pipeline.h"
#include "headmotion/seed.h"
#include "headmotion/systems.h"
#include "headmotion/vad.h"

namespace headmotion {

// ---- load takes, speaking mask, split into pieces, features ---------------------------------------

Take loadTake(const TakeSpec& spec, int index, const ExperimentConfig& config) {
    Take t;
    t.index = index;
    t.spec = spec;
    t.analysis = loadSpeech(spec.audio).analysis;
    t.motion = loadMotion(spec.motion, config.motion.joint, config.motion.relativeTo, kFrameRate);
    t.alignment = alignDurations(t.analysis.duration(), t.motion.duration());
    t.frames = std::min<Eigen::Index>(frameCount(t.analysis.samples.size()), t.motion.frames());
    if (t.frames < 2 * config.regression.context + 2)
        failInput(spec.audio, "", "too short for the experiment (" + std::to_string(t.frames) + " frames)");
    return t;
}

FrameMask speakingMask(const Take& take, const ExperimentConfig& config) {
    FrameMask speaking = take.spec.segments.empty() ? voiceActivity(take.analysis, config.vad)
                                                    : readSegments(take.spec.segments, frameCount(take.analysis.samples.size()));
    speaking.resize(std::size_t(take.frames));
    for (Eigen::Index t = 0; t < take.frames; ++t)
        if (!take.motion.valid[std::size_t(t)]) speaking[std::size_t(t)] = 0;
    return speaking;
}

std::vector<Cut> cutTake(const SplitSpec& split, int take, int takes, Eigen::Index n, const ExperimentConfig& config,
                         const std::string& name) {
    std::vector<Cut> cuts;
    if (split.kind == SplitSpec::Kind::Kfold) {
        cuts = foldCuts(split.folds, split.fold, take, takes, n, 2 * Eigen::Index(config.metrics.window), name);
    } else if (split.kind == SplitSpec::Kind::Time) {
        const Eigen::Index a = Eigen::Index(std::llround(double(n) * split.trainFraction));
        const Eigen::Index b = Eigen::Index(std::llround(double(n) * (split.trainFraction + split.validFraction)));
        cuts = {{kTrain, 0, a}, {kValid, a, b}, {kTest, b, n}};
    } else {
        const std::vector<int>* lists[kSplitCount] = {&split.train, &split.valid, &split.test};
        for (int s = 0; s < kSplitCount; ++s)
            if (std::find(lists[s]->begin(), lists[s]->end(), take) != lists[s]->end()) cuts = {{s, 0, n}};
    }
    cuts.erase(std::remove_if(cuts.begin(), cuts.end(), [](const Cut& c) { return c.end <= c.start; }), cuts.end());
    return cuts;
}

TakeFeatures takeFeatures(const Signal& analysis) { return {waveformFrames(analysis), mfcc39(analysis), fbank27(analysis), f0e6(analysis)}; }

std::vector<Piece> cutPieces(const Take& take, const TakeFeatures& f, const FrameMask& speaking, const std::vector<Cut>& cuts) {
    const Eigen::MatrixXf rot = take.motion.rotvec.leftCols(take.frames).cast<float>();
    std::vector<Piece> out;
    for (const Cut& c : cuts) {
        const Eigen::Index a = c.start, len = c.end - c.start;
        Piece p;
        p.take = take.index;
        p.split = c.split;
        p.start = a;
        p.waveform = f.waveform.middleCols(a, len);
        p.mfcc = f.mfcc.middleCols(a, len);
        p.fbank = f.fbank.middleCols(a, len);
        p.f0e = f.f0e.middleCols(a, len);
        p.motion = rot.middleCols(a, len);
        p.speaking.assign(speaking.begin() + a, speaking.begin() + a + len);
        out.push_back(std::move(p));
    }
    return out;
}

void addTrainingLag(LagInput& all, const Take& take, const FrameMask& speaking, const std::vector<Cut>& cuts) {
    const Eigen::Index n = Eigen::Index(speaking.size());
    const LagOptions defaults;
    for (const Cut& c : cuts) {
        if (c.split != kTrain) continue;
        FrameMask use(speaking.size(), 0), valid(speaking.size(), 0);
        for (Eigen::Index t = c.start; t < c.end && t < n; ++t)
            use[std::size_t(t)] = speaking[std::size_t(t)], valid[std::size_t(t)] = take.motion.valid[std::size_t(t)];
        appendLagInput(all, lagInput(take.analysis, take.motion.rotvec.leftCols(n), valid, use),
                       int(std::lround(defaults.maxLagSeconds * kFrameRate)) + 1);
    }
}

const std::array<PieceFeature, kTable1FeatureCount>& table1Members() {
    static const std::array<PieceFeature, kTable1FeatureCount> m = {&Piece::f0e,      &Piece::fbank, &Piece::mfcc,
                                                                    &Piece::waveform, &Piece::wAe,   &Piece::wCccae};
    return m;
}

PieceFeature regressionInput(const std::string& feature) {
    for (int f = 0; f < kTable1FeatureCount; ++f)
        if (feature == kTable1Features[f]) return table1Members()[std::size_t(f)];
    throw std::logic_error("regression input '" + feature + "' is not a feature of the experiment");
}

std::vector<SequenceView> views(const std::vector<Piece>& pieces, int split, PieceFeature feature) {
    std::vector<SequenceView> v;
    for (const Piece& p : pieces)
        if (p.split == split) v.push_back({&(p.*feature), &p.motion, &p.speaking});
    return v;
}

std::vector<SplitSummary> splitSummaries(const std::vector<Piece>& pieces) {
    std::vector<SplitSummary> out;
    for (int s = 0; s < kSplitCount; ++s) {
        SplitSummary sum;
        sum.split = splitName(s);
        std::ostringstream what;
        for (const Piece& p : pieces)
            if (p.split == s) {
                sum.frames += p.frames();
                for (uint8_t m : p.speaking) sum.speakingFrames += m;
                if (!what.str().empty()) what << "; ";
                what << "take " << p.take << " " << fixedText(double(p.start) / kFrameRate, 1) << "–"
                     << fixedText(double(p.start + p.frames()) / kFrameRate, 1) << " s";
            }
        sum.seconds = double(sum.frames) / kFrameRate;
        sum.what = what.str();
        out.push_back(sum);
    }
    return out;
}

// ---- training ------------------------------------------------------------------------------------

PretrainedAutoencoder pretrainWaveformAutoencoder(const ExperimentConfig& config, const std::vector<SequenceView>& train,
                                                  const std::vector<SequenceView>& valid, const TrainHooks& hooks) {
    PretrainedAutoencoder p;
    p.model = makeEmbedder(config.cccae, "autoencoder", 0.0, seedFor(config.seed, seed_tag::kPretrainInit));
    p.layers = pretrainEmbedder(p.model, train, valid, config.cccae, seedFor(config.seed, seed_tag::kPretrainLayers), hooks);
    for (const auto& r : p.layers) p.cancelled |= r.cancelled;
    return p;
}

Trained<WaveformEmbedder> fineTuneAe(const WaveformEmbedder& pretrained, const std::vector<Piece>& pieces, const ExperimentConfig& config,
                                     const TrainHooks& hooks) {
    Trained<WaveformEmbedder> out;
    out.model = makeEmbedder(config.cccae, "ae", 0.0, seedFor(config.seed, seed_tag::kAeInit));
    const EmbedderTraining t = trainEmbedder(out.model, views(pieces, kTrain, &Piece::waveform), views(pieces, kValid, &Piece::waveform),
                                             config.cccae, seedFor(config.seed, seed_tag::kAeFineTune), hooks, &pretrained);
    out.cancelled = t.fineTuning.cancelled;
    out.line = trainingLine("ae", t, config.cccae);
    return out;
}

Trained<PostFilter> trainPostFilterStage(const std::vector<Piece>& pieces, const ExperimentConfig& config, const TrainHooks& hooks) {
    Trained<PostFilter> out;
    out.model = makePostFilter(config.postfilter, seedFor(config.seed, seed_tag::kPostFilterInit));
    const auto r = trainPostFilter(out.model, views(pieces, kTrain, &Piece::motion), views(pieces, kValid, &Piece::motion), config.postfilter,
                                   seedFor(config.seed, seed_tag::kPostFilterTrain), hooks);
    for (const auto& x : r) out.cancelled |= x.cancelled;
    out.line = "postfilter: " + std::to_string(r.back().epochs) + " epochs (best " + std::to_string(r.back().bestEpoch) +
               "), valid reconstruction MSE " + fixedText(r.back().bestValidLoss, 4) + " (corruption " + config.postfilter.corruption + ")";
    return out;
}

std::vector<CccaePiece> cccaePieces(const std::vector<Piece>& pieces) {
    std::vector<CccaePiece> out;
    for (const Piece& p : pieces) out.push_back({p.split, {&p.waveform, &p.motion, &p.speaking}});
    return out;
}

void embedW(std::vector<Piece>& pieces, const WaveformEmbedder& ae, std::vector<Eigen::MatrixXf>&& wCccae, int threads) {
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        pieces[i].wAe = ae.embed(pieces[i].waveform, threads);
        pieces[i].wCccae = std::move(wCccae[i]);
    }
}

RegressorsTraining trainRegressors(const std::vector<Piece>& pieces, const ExperimentConfig& config, const TrainHooks& hooks,
                                   const std::function<void(const std::string&)>& onStage) {
    RegressorsTraining out;
    uint64_t tag = seed_tag::kRegressorFirst;
    for (const std::string& id : regressionIds()) {
        if (id == "cccae") continue;  // trained with the CCCAE (trainCccae)
        if (onStage) onStage(systemLabel(id) + ": regression on ±" + std::to_string(config.regression.context) + " frames");
        const PieceFeature feature = regressionInput(findSystem(id)->feature);
        const auto tr = views(pieces, kTrain, feature), va = views(pieces, kValid, feature);
        ContextRegressor m = makeRegressor(config.regression, id, int(tr.front().features->rows()), seedFor(config.seed, tag));
        const RegressorTraining t = trainRegressor(m, tr, va, config.regression, seedFor(config.seed, tag + 1), hooks, "M_" + id, config.metrics);
        if (t.fineTuning.cancelled) {
            out.cancelled = true;
            return out;
        }
        out.lines.push_back(trainingLine("M_" + id, t, config.regression));
        out.models[id] = std::move(m);
        tag += 2;
    }
    return out;
}

std::string trainingLine(const std::string& name, const EmbedderTraining& t, const CccaeConfig& config) {
    return name + ": " + std::to_string(t.fineTuning.epochs) + " epochs (best " + std::to_string(t.fineTuning.bestEpoch) +
           "), valid reconstruction MSE " + fixedText(t.validReconstruction, 4) + ", valid deep-CCA (sum of top " +
           std::to_string(config.ccaComponents) + ") " + fixedText(t.validCca, 3);
}

std::string trainingLine(const std::string& name, const RegressorTraining& t, const RegressionConfig& config) {
    const std::string watched = config.stopOn == "local_cca" ? "valid 1 - local CCA " : "valid MSE (normalised) ";
    return name + ": " + std::to_string(t.fineTuning.epochs) + " epochs (best " + std::to_string(t.fineTuning.bestEpoch) + "), " +
           watched + fixedText(t.fineTuning.bestValidLoss, 4) + ", train MSE " + fixedText(t.fineTuning.finalTrainLoss, 4);
}

}  // namespace headmotion
