// runExperiment: data → models → metrics → files (experiment.h).
#include "headmotion/experiment.h"

#include <algorithm>
#include <cmath>

#include "headmotion/cca_context.h"
#include "headmotion/error.h"
#include "headmotion/lag.h"
#include "headmotion/pipeline.h"
#include "kfold.h"

namespace headmotion {

// ---- the run: the pipeline's stages in order (pipeline.h) -----------------------------------------

namespace {

class Runner {
public:
    explicit Runner(const ExperimentOptions& o) : opt_(o), cfg_(o.config) {}
    ExperimentResults run();

private:
    const ExperimentOptions& opt_;
    ExperimentConfig cfg_;
    std::vector<Piece> pieces_;
    ExperimentResults res_;

    void load(RunShell& shell);
    void analyseLag(RunShell& shell, const LagInput& training);
};

void Runner::load(RunShell& shell) {
    shell.stage("loading " + std::to_string(opt_.takes.size()) + " take(s)");
    LagInput training;
    for (std::size_t k = 0; k < opt_.takes.size(); ++k) {
        shell.checkCancel();
        const TakeSpec& spec = opt_.takes[k];
        const Take take = loadTake(spec, int(k), cfg_);
        const std::string name = "take " + std::to_string(k);
        shell.log(name + ": " + spec.audio + " + " + spec.motion + ": " + describe(take.alignment) +
                  (take.alignment.mismatchReported ? "  (durations differ: the shorter is used)" : ""));
        if (take.alignment.mismatchReported && opt_.warning)
            opt_.warning(name + ": " + describe(take.alignment) + "; the shorter is used (" + spec.audio + ", " + spec.motion + ")");
        const FrameMask speaking = speakingMask(take, cfg_);
        shell.progress(shell.stageTag() + " features of " + name);
        const TakeFeatures features = takeFeatures(take.analysis);
        const long sp = long(std::count_if(speaking.begin(), speaking.end(), [](uint8_t s) { return s != 0; }));
        shell.log(name + ": " + std::to_string(take.frames) + " frames (" + fixedText(double(take.frames) / kFrameRate, 1) + " s), " +
                  fixedText(100.0 * double(sp) / double(take.frames), 1) + " % speaking (" + (spec.segments.empty() ? "VAD" : spec.segments) + ")");
        res_.takes.push_back(spec.audio + " : " + spec.motion);
        const std::vector<Cut> cuts = cutTake(opt_.split, int(k), int(opt_.takes.size()), take.frames, cfg_, spec.audio);
        if (cuts.empty()) shell.log(name + " is in no split: not used");
        for (Piece& p : cutPieces(take, features, speaking, cuts)) pieces_.push_back(std::move(p));
        addTrainingLag(training, take, speaking, cuts);
    }
    analyseLag(shell, training);
    res_.splits = splitSummaries(pieces_);
    for (const SplitSummary& s : res_.splits)
        shell.log(s.split + ": " + fixedText(s.seconds, 1) + " s, " + std::to_string(s.speakingFrames) + " speaking frames (" + s.what + ")");
    if (res_.splits[kTrain].speakingFrames < 2 * cfg_.cccae.bottleneck + 2)
        failInput(opt_.takes[0].audio, "", "the training split has only " + std::to_string(res_.splits[kTrain].speakingFrames) +
                                               " speaking frames");
    if (res_.splits[kTest].speakingFrames == 0) failInput(opt_.takes[0].audio, "", "the test split has no speaking frames");
}

// The training split's lag analysis, and the CCA context it chooses when asked to.
void Runner::analyseLag(RunShell& shell, const LagInput& training) {
    if (!training.features.empty()) {
        LagOptions lag;
        lag.seed = cfg_.seed;  // lag.cpp draws its shifts from seedFor(seed, its tag)
        res_.lag = lagAnalysis(training, lag);
        for (const LagCurve& c : res_.lag) shell.log("lag (training split): " + describe(c));
    }
    if (cfg_.cccae.ccaContext == kCcaContextAuto) {
        cfg_.cccae.ccaContext = chooseCcaContext(res_.lag, &res_.ccaContext);
        res_.config.cccae.ccaContext = cfg_.cccae.ccaContext;  // config.json records the number
        shell.log(res_.ccaContext);
    } else if (cfg_.cccae.ccaContext > 0) {
        res_.ccaContext = "cca_context: K = " + std::to_string(cfg_.cccae.ccaContext) + " frames (as given)";
    }
}

ExperimentResults Runner::run() {
    if (opt_.takes.empty()) throw UsageError("experiment: at least one --take is needed");
    validateSplit(opt_.split, int(opt_.takes.size()));
    cfg_.threads = nn::resolveThreads(cfg_.threads);
    validateConfig(cfg_, "config");
    RunShell shell(opt_, 10);
    res_.config = cfg_;
    res_.split = opt_.split.text;
    res_.commandLine = opt_.commandLine;
    shell.log("headmotion experiment, " + std::to_string(cfg_.threads) + " threads, seed " + std::to_string(cfg_.seed) + (cfg_.quick ? ", --quick" : ""));
    if (!opt_.commandLine.empty()) shell.log("command: " + opt_.commandLine);
    load(shell);

    // The waveform embedding: AE and CCCAE from one pre-trained autoencoder (models/pretrained.hmm,
    // what every alpha of the sweep starts from); the post-filter before the CCCAE it filters.
    const TrainHooks h = shell.hooks(cfg_.threads);
    shell.stage("pre-training the waveform autoencoder (layer-wise)");
    const PretrainedAutoencoder pre = pretrainWaveformAutoencoder(cfg_, views(pieces_, kTrain, &Piece::waveform),
                                                                  views(pieces_, kValid, &Piece::waveform), h);
    shell.requireNotCancelled(pre.cancelled);
    shell.stage("AE (alpha = 0): fine-tuning");
    const Trained<WaveformEmbedder> ae = fineTuneAe(pre.model, pieces_, cfg_, h);
    shell.requireNotCancelled(ae.cancelled);
    shell.log(ae.line);
    shell.stage("post-filter: denoising autoencoder on clean training motion");
    const Trained<PostFilter> pf = trainPostFilterStage(pieces_, cfg_, h);
    shell.requireNotCancelled(pf.cancelled);
    shell.log(pf.line);
    CccaeHooks ch;
    ch.threads = cfg_.threads;
    ch.cancel = opt_.cancel;
    ch.onStage = [&shell](const std::string& name) { shell.stage(name); };
    ch.onEpoch = [&h](const nn::EpochReport& r, const CccaeState&) { h.onEpoch(r); };
    CccaeTraining cccae = trainCccae(pre.model, cfg_.cccae.alpha, cccaePieces(pieces_), cfg_, &pf.model, ch);
    shell.requireNotCancelled(cccae.cancelled);
    for (const auto& line : cccae.training) shell.log(line);
    embedW(pieces_, ae.model, std::move(cccae.features), cfg_.threads);
    RegressorsTraining regressions = trainRegressors(pieces_, cfg_, h, [&shell](const std::string& name) { shell.stage(name); });
    shell.requireNotCancelled(regressions.cancelled);
    for (const auto& line : regressions.lines) shell.log(line);
    res_.training = {ae.line, cccae.training.front()};  // the paper's order
    res_.training.insert(res_.training.end(), regressions.lines.begin(), regressions.lines.end());
    res_.training.insert(res_.training.end(), {cccae.training.back(), pf.line});

    ModelSet models;
    ExperimentConfig made = cfg_;
    made.threads = 0;  // the models do not depend on it, so their files do not either
    models.configJson = configJson(made);
    models.pretrained = pre.model;
    models.hasPretrained = models.hasPostfilter = true;
    models.postfilter = pf.model;
    models.embedders = {{"ae", ae.model}, {"cccae", cccae.cccae}};
    models.regressors = std::move(regressions.models);
    models.regressors["cccae"] = cccae.regressor;

    shell.stage("evaluating: Table 1, Table 2, chance distribution, SD");
    const std::vector<ScoredStretch> scored = predictPieces(pieces_, models, cccae, cfg_.threads);
    const ScoreOptions score{cfg_.metrics, cfg_.threads, cfg_.cccae.ccaContext > 0 ? couplingLagFrames(res_.lag) : 0};
    scoreTables(scored, splitBlocks(scored), evaluatedSystems(), score, res_, [&shell](const std::string& l) { shell.log(l); });
    shell.stage("writing tables, figures, report and models");
    res_.seconds = shell.seconds();
    writeExperimentFolder(shell.dir(), experimentRecord(opt_, cfg_, scored), res_, scored, &models);
    shell.publish();
    return res_;
}

}  // namespace

ExperimentResults runExperiment(const ExperimentOptions& options) {
    if (options.split.kind == SplitSpec::Kind::Kfold && options.split.fold == 0) return runKfoldExperiment(options);
    Runner r(options);
    return r.run();
}

}  // namespace headmotion
