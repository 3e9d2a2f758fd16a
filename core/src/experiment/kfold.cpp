// Cross-validation: the pooled run of K folds (experiment.h).
#include "kfold.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <map>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/pipeline.h"

namespace headmotion {

// ---- the pooled run -----------------------------------------------------------------------------

namespace {

class KfoldRun {
public:
    explicit KfoldRun(const ExperimentOptions& o) : opt_(o), K_(o.split.folds) {}
    ExperimentResults run();

private:
    const ExperimentOptions& opt_;
    const int K_;
    std::vector<ScoredStretch> stretches_;  // the folds' test stretches; time order once every fold ran
    std::vector<ScoredStretch> training_;   // their train stretches, for local CCA fitted on the train split
    std::deque<std::array<Eigen::MatrixXf, kTable1FeatureCount>> features_;  // theirs, as each fold computed them
    std::vector<std::string> systems_;
    ExperimentResults res_;

    void runFold(RunShell& shell, int k);
    void collect(int fold, const ExperimentFolder& f);
    void collectSplit(int fold, const ExperimentFolder& f, int split, std::vector<ScoredStretch>& into, bool features);
    SplitSummary testSummary() const;
};

void KfoldRun::collect(int fold, const ExperimentFolder& f) {
    collectSplit(fold, f, kTest, stretches_, true);
    // The train split for local CCA fitted on it (the configured fit, or beside it in the report);
    // Table 1's features only where that is the configured fit.
    collectSplit(fold, f, kTrain, training_, f.config.metrics.fit == LocalCcaFit::kTrain);
}

void KfoldRun::collectSplit(int fold, const ExperimentFolder& f, int split, std::vector<ScoredStretch>& into, bool features) {
    const MotionTrack truth = f.truth(split);
    std::vector<std::pair<std::string, MotionTrack>> pred;
    for (const std::string& s : f.predictedSystems(split)) pred.emplace_back(s, f.prediction(s, split));
    if (systems_.empty())
        for (const auto& [s, m] : pred) systems_.push_back(s);
    const ModelSet models = features ? loadModels(f.paths.models()) : ModelSet{};
    const int threads = f.config.threads;
    Eigen::Index row = 0;
    std::map<int, SpeechAudio> audio;
    for (const ExperimentPiece& p : f.pieces) {
        if (p.split != split) continue;
        ScoredStretch t;
        t.split = split;
        t.fold = fold;
        t.take = p.take;
        t.start = p.start;
        t.truth = truth.rotvec.middleCols(row, p.frames);
        t.speaking.assign(truth.speaking.begin() + row, truth.speaking.begin() + row + p.frames);
        for (const auto& [s, m] : pred) t.predictions.emplace_back(s, m.rotvec.middleCols(row, p.frames));
        if (!features) {
            into.push_back(std::move(t));
            row += p.frames;
            continue;
        }
        // Table 1's features of the stretch, as the fold computed them: from the whole take, and
        // the W features through the fold's own AE and CCCAE.
        if (!audio.count(p.take)) audio.emplace(p.take, loadSpeech(opt_.takes[std::size_t(p.take)].audio));
        const TakeFeatures all = takeFeatures(audio.at(p.take).analysis);
        auto& mine = features_.emplace_back();
        const Eigen::MatrixXf* whole[4] = {&all.f0e, &all.fbank, &all.mfcc, &all.waveform};
        for (int k = 0; k < 4; ++k) mine[std::size_t(k)] = whole[k]->middleCols(p.start, p.frames);
        mine[4] = models.embedders.at("ae").embed(mine[3], threads);
        mine[5] = models.embedders.at("cccae").embed(mine[3], threads);
        for (int k = 0; k < kTable1FeatureCount; ++k) t.features[std::size_t(k)] = &mine[std::size_t(k)];
        into.push_back(std::move(t));
        row += p.frames;
    }
}

// Fold k as an ordinary experiment in folds/fold<k>, then its test stretches collected.
void KfoldRun::runFold(RunShell& shell, int k) {
    const std::string tag = "fold " + std::to_string(k) + "/" + std::to_string(K_) + ": ";
    ExperimentOptions o = opt_;
    o.split.fold = k;
    o.split.text = opt_.split.text + " (fold " + std::to_string(k) + ")";
    o.outDir = foldFolder(shell.dir(), k);
    o.commandLine = opt_.commandLine.empty() ? "" : opt_.commandLine + "  (fold " + std::to_string(k) + " of " + std::to_string(K_) + ")";
    o.progress = [&shell, tag](const std::string& line) { shell.progress(tag + line); };
    o.log = [&shell, tag](const std::string& line) { shell.log(tag + line); };
    if (k > 1) o.warning = nullptr;  // the same takes: warned once
    const ExperimentResults r = runExperiment(o);
    if (k == 1) {
        res_.config = r.config;
        res_.takes = r.takes;
        res_.lag = r.lag;  // fold 1's training split (the report says so)
    }
    for (const SplitSummary& s : r.splits) {
        SplitSummary x = s;
        x.split = "fold" + std::to_string(k) + " " + s.split;
        res_.splits.push_back(x);
    }
    for (const std::string& line : r.training) res_.training.push_back("fold " + std::to_string(k) + ": " + line);
    const std::string line = tag + "done; its folder is folds/fold" + std::to_string(k);
    shell.log(line);
    shell.progress(line);
    collect(k, openExperimentFolder(foldFolder(shell.dir(), k)));
}

SplitSummary KfoldRun::testSummary() const {
    SplitSummary t;
    t.split = "test";
    std::ostringstream what;
    for (const ScoredStretch& p : stretches_) {
        t.frames += p.frames();
        for (uint8_t s : p.speaking) t.speakingFrames += s;
        what << (what.str().empty() ? "" : "; ") << "fold " << p.fold << ": take " << p.take << " " << fixedText(double(p.start) / kFrameRate, 1)
             << "–" << fixedText(double(p.start + p.frames()) / kFrameRate, 1) << " s";
    }
    t.seconds = double(t.frames) / kFrameRate;
    t.what = what.str();
    return t;
}

ExperimentResults KfoldRun::run() {
    if (opt_.takes.empty()) throw UsageError("experiment: at least one --take is needed");
    if (K_ < 2) throw UsageError("--split " + opt_.split.text + ": the number of folds must be at least 2");
    RunShell shell(opt_, 0);
    shell.log("headmotion experiment, cross-validation " + opt_.split.text + ": " + std::to_string(K_) +
              " folds, each an experiment of its own in folds/fold<k>");
    if (!opt_.commandLine.empty()) shell.log("command: " + opt_.commandLine);
    for (int k = 1; k <= K_; ++k) runFold(shell, k);
    std::stable_sort(stretches_.begin(), stretches_.end(),
                     [](const ScoredStretch& a, const ScoredStretch& b) { return a.take != b.take ? a.take < b.take : a.start < b.start; });
    res_.split = opt_.split.text;
    res_.commandLine = opt_.commandLine;
    res_.splits.insert(res_.splits.begin(), testSummary());
    shell.progress("pooling the " + std::to_string(K_) + " folds' test stretches: Table 1, Table 2, chance, SD");
    shell.checkCancel();
    const ScoreOptions score{res_.config.metrics, res_.config.threads, 0};
    std::vector<ScoredStretch> withTraining;
    if (!training_.empty()) {
        withTraining = stretches_;
        withTraining.insert(withTraining.end(), training_.begin(), training_.end());
    }
    scoreTables(training_.empty() ? stretches_ : withTraining, foldBlocks(stretches_, K_), systems_, score, res_, [&shell](const std::string& l) { shell.log(l); });
    res_.seconds = shell.seconds();
    writeExperimentFolder(shell.dir(), experimentRecord(opt_, res_.config, stretches_), res_, stretches_, nullptr);
    shell.publish();
    return res_;
}

}  // namespace

ExperimentResults runKfoldExperiment(const ExperimentOptions& options) {
    KfoldRun r(options);
    return r.run();
}

}  // namespace headmotion
