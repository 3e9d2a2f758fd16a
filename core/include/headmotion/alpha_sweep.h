// The alpha sweep: the CCCAE and its regressor trained again for another alpha, every alpha from
// the same starting point, each result kept under DIR/alpha/<alpha>/. No GL and no threads of
// its own: the CLI (`headmotion alpha-sweep`) calls it directly, the GUI's alpha slider from its
// worker (app/gui/alpha_sweep_job.h).
//
//   AlphaSweep sweep(openExperimentFolder("out/experiment"));  // models, take audio, saved alphas
//   const AlphaResult* r = sweep.result(0.5, hooks);           // saved: loaded; else trained + saved
//   r->predictions[kTest].at("cccae")                          // 3 × n radians, the CSV's rows
//   r->score("cccae_pf", kTest)                                // Table 2's numbers for that split
//   sweep.writeSweep();                                        // alpha_sweep.csv + figures/alpha_sweep.{pdf,svg,png}
//   AlphaSweep other(folder, 0, {}, LocalCcaFit::kWindow);     // scored under another local-CCA fit
//
// WHAT AN ALPHA IS. The experiment makes its own CCCAE with the same stage (pipeline.h trainCccae), so:
//   start    the pre-trained autoencoder: the alpha-independent greedy layer-wise pre-training of
//            the waveform autoencoder with its input and motion normalisers
//            (pretrainWaveformAutoencoder, seed_tag::kPretrainInit and kPretrainLayers). The
//            experiment saves it as models/pretrained.hmm. A version 1 folder without that file
//            gets it RECOMPUTED, deterministically from config.json's seed and settings, in memory
//            (nothing is written to models/); the CCCAE of such a folder was trained with other
//            seeds, so its own alpha is not reproduced there.
//   CCCAE    fine-tuned at alpha from that start with config.json's cccae.train budget and early
//            stopping (--quick's when the experiment was quick), seed seed_tag::kCccaeFineTune with alpha;
//   W        its bottleneck on every piece of every split;
//   M_CCCAE  the regression net on ±context frames of W, initialised with kCccaeRegressorInit,
//            layer-wise pre-trained and trained (config.json's regression budget, early stopping
//            on regression.stop_on) with kCccaeRegressorTrain, both with alpha;
//   predictions of every piece, raw (cccae) and through the experiment's post-filter (cccae_pf;
//            the post-filter is trained on motion alone, so it does not depend on alpha).
// Nothing carries over from one alpha to the next: the result at an alpha is the same, bit for
// bit at every thread count, whatever was trained before it. At the experiment's own alpha it is
// the experiment's cccae / cccae_pf: its predictions and its table2 rows.
// An alpha counts to the thousandth (alphaKey): 0.2501 is 0.25, trained at 0.25 (the
// experiment's own alpha keeps its exact value).
//
// DIR/alpha/<alphaText>/ ("0.25", "1"), complete or absent (built in the run shell's staged
// folder and moved into place whole; names starting with '.' are not results):
//   models/cccae.hmm, models/regression_cccae.hmm (+ .npz, config.json)    models.h saveModels
//   predictions/{cccae,cccae_pf}_{train,valid,test}.csv   motion_csv.h, the experiment's rows
//   table2.csv    table2.csv's columns and rows for cccae and cccae_pf (the pipeline's scorer,
//                 pooled over the split's pieces, with the sweep's metric options; every
//                 digit, %.17g; p_value nan): pooled rows with an empty take, and a row per take
//                 for a split of several takes
//   alpha.json    alpha, seed, config (config.json without threads and format_version: the
//                 numbers do not depend on the thread count; metrics.local_cca.fit the fit its
//                 table2.csv was scored under), threads (informative), seconds,
//                 what it started from, the training lines
// A folder there trained with the experiment's seed and config is loaded, never trained again;
// one trained with another seed or config (or not saying which) is trained again and replaced.
// metrics.local_cca.fit is not part of that match: the models and predictions do not depend on
// it (early stopping scores a CCA refitted per window whatever it says), so a folder scored
// under another fit (alpha.json's config; none recorded: 'window') is loaded, its folder left
// as it is, and its rows rescored under the sweep's fit.
// One that cannot be read (or a folder in alpha/
// whose name is not an alpha) is an InputError naming it when the sweep opens, before anything
// is trained or written.
#pragma once
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/metrics.h"
#include "headmotion/models.h"
#include "headmotion/pipeline.h"
#include "headmotion/report.h"

namespace headmotion {

// ---- the data -----------------------------------------------------------------------------------

struct AlphaSweepPiece {
    int take = 0;
    int split = kTrain;
    Eigen::Index start = 0;        // first frame in the take
    Eigen::MatrixXf waveform;      // 100 × n raw frames
    Eigen::MatrixXf motion;        // 3 × n radians
    FrameMask speaking;            // n
};

struct AlphaSweepData {
    std::vector<AlphaSweepPiece> pieces;  // by split, each split's pieces in its CSV's order
    std::vector<std::string> audio;    // per take
};

// The pieces of every split from the folder, with each take's waveform frames; `audio` (index =
// take, "" = as recorded) overrides the takes' recorded audio. InputError naming the file for a
// missing/corrupt ground truth or audio, or audio too short for the motion it should cover.
AlphaSweepData loadAlphaSweepData(const ExperimentFolder& folder, const std::vector<std::string>& audio = {});

// What one alpha costs at most, in epochs, from config.json.
struct AlphaBudget {
    int cccaeEpochs = 0, cccaePatience = 0;
    int regressionLayers = 0, regressionPretrainEpochs = 0;  // pre-training: epochs per hidden layer
    int regressionEpochs = 0, regressionPatience = 0;
    std::string stopOn;                                      // "local_cca" or "mse"
    int totalEpochs() const;
    // "CCCAE fine-tuning <= 40 epochs (patience 5), M_CCCAE layer-wise pre-training 2 epochs x 3
    // layers, then <= 20 epochs (early stopping on the validation local CCA, patience 4)"
    std::string describe() const;
};
AlphaBudget alphaBudget(const ExperimentConfig& config);

// ---- the sweep ------------------------------------------------------------------------------------

struct AlphaResult {
    double alpha = 0;
    bool saved = false;            // loaded from DIR/alpha/<alpha>/ (not trained by this object)
    int threads = 0;               // what it was trained with
    double seconds = 0;            // its training time
    std::string startedFrom;       // "models/pretrained.hmm" or "pre-training recomputed from seed S"
    std::vector<std::string> training;
    WaveformEmbedder cccae;
    ContextRegressor regressor;
    // [split]["cccae" | "cccae_pf"]: 3 × frames(split), the rows of the split's CSV.
    std::array<std::map<std::string, Eigen::MatrixXf>, kSplitCount> predictions;
    std::vector<Table2Row> scores;  // split → system → pooled then per take (pValue NaN)
    // A row of `scores`, nullptr when absent; take -1 is the pooled row.
    const Table2Row* score(const std::string& system, int split, int take = -1) const;
};

// Where a sweep is (one line each time an epoch ends or a stage starts).
struct AlphaProgress {
    double alpha = 0;
    int index = 0, count = 1;      // this alpha among the ones asked for (0-based)
    std::string stage;             // "pre-training", "CCCAE", "regression", "saving"
    std::string model;             // the epoch report's model name
    int epoch = 0, maxEpochs = 0;  // within the model
    double loss = 0;               // the epoch's training loss
    double fraction = 0;           // of this alpha's budget, epochs weighted by their cost (early stopping ends it sooner)
    double secondsLeft = -1;       // for every alpha still to train (an upper bound); < 0 unknown
    std::string line;              // all of it, for a log or a status line
};

struct AlphaSweepHooks {
    const std::atomic<bool>* cancel = nullptr;
    std::function<void(const AlphaProgress&)> onProgress;
    std::function<void(const std::string&)> onLog;          // what is loaded, trained, saved
    // After every epoch with the state of the weights (the GUI's snapshots).
    std::function<void(const nn::EpochReport&, const CccaeState&)> onEpoch;
};

class AlphaSweep {
public:
    // Opens the sweep of an experiment folder: its models (InputError naming DIR/models when
    // there are none), models/pretrained.hmm when there (else recomputed at the first training),
    // the ground truth and every saved DIR/alpha/<alpha>/ (InputError naming the first that
    // cannot be read). The takes' audio (`audio` as loadAlphaSweepData) is read at the first
    // training. `threads` <= 0: config.json's; the results do not depend on it. `fit`: score local
    // CCA under it instead of config.json's metrics.local_cca.fit (the models are the same).
    explicit AlphaSweep(ExperimentFolder folder, int threads = 0, const std::vector<std::string>& audio = {},
                        std::optional<LocalCcaFit> fit = std::nullopt);
    ~AlphaSweep();
    AlphaSweep(const AlphaSweep&) = delete;
    AlphaSweep& operator=(const AlphaSweep&) = delete;

    const ExperimentFolder& folder() const { return folder_; }
    double experimentAlpha() const { return folder_.config.cccae.alpha; }
    // What every score of the sweep is computed with: config.json's, under the fit asked for.
    const MetricOptions& metrics() const { return metrics_; }
    int threads() const { return threads_; }
    AlphaBudget budget() const { return alphaBudget(folder_.config); }
    // "the pre-trained autoencoder (models/pretrained.hmm)" or "... (recomputed from seed S: the
    // folder predates models/pretrained.hmm)".
    std::string startsFrom() const;
    const PostFilter* postfilter() const { return models_.hasPostfilter ? &models_.postfilter : nullptr; }

    // The result at `alpha` if it is saved or was trained by this object, else nullptr.
    const AlphaResult* find(double alpha) const;
    // Every result there is, by alpha.
    std::vector<const AlphaResult*> results() const;
    // The result at `alpha`: found, or trained and saved to DIR/alpha/<alpha>/ (blocking).
    // nullptr when cancelled (nothing saved). InputError for an alpha outside [0, 100].
    const AlphaResult* result(double alpha, const AlphaSweepHooks& hooks = {});
    // result() for each alpha in order, progress counted over the list, then (`writeSweepFiles`)
    // writeSweep()'s files. One run of the pipeline's run shell (pipeline.h RunShell) over DIR with
    // Staging::Keep: everything is written in the staged folder; each trained alpha is put in
    // place as soon as it is saved, the sweep's files and DIR/alpha_sweep_log.txt (the run's log:
    // the lines hooks.onLog gets) once every alpha is done. Stops at a cancel and returns the
    // alphas done before it; nothing else is written then, and a failure (an exception) leaves
    // the same: DIR as it was but for the alphas already in place.
    std::vector<const AlphaResult*> run(const std::vector<double>& alphas, const AlphaSweepHooks& hooks = {},
                                        bool writeSweepFiles = false);

    // DIR/alpha_sweep.csv (alpha,system,split,take,nmse,local_cca,ci_low,ci_high for every result,
    // by alpha, 12 decimals) and DIR/figures/alpha_sweep.{pdf,svg,png} (test local CCA with its interval and
    // NMSE against alpha, the test split's chance mean and 95th percentile as a band): run({}, {}, true).
    void writeSweep();

    // The predictions of one split (rows of `take` only; -1: all rows) for these weights: what
    // the regression stage's snapshots show.
    std::map<std::string, Eigen::MatrixXf> predict(const CccaeState& state, int split, int take = -1) const;
    // The rows of a split's CSV that belong to `take` (-1: all).
    std::vector<Eigen::Index> rowsOf(int split, int take) const;
    // Table 2's rows (AlphaResult::scores) of these predictions of every split ([split][system],
    // the splits' CSV rows), under metrics().
    std::vector<Table2Row> score(const std::array<std::map<std::string, Eigen::MatrixXf>, kSplitCount>& predictions) const;

private:
    const WaveformEmbedder& pretrained(RunShell& shell, double alpha, const AlphaSweepHooks& hooks, int index, int count);
    const AlphaResult* train(RunShell& shell, double alpha, const AlphaSweepHooks& hooks, int index, int count, int remainingAfter,
                             double secondsPerAlpha);
    void loadSaved();
    std::unique_ptr<AlphaResult> collect(double alpha, CccaeTraining&& training) const;  // predictions and scores
    std::string save(RunShell& shell, const AlphaResult& result, const std::string& budget) const;  // DIR/alpha/<alpha>/
    void writeSweep(const ExperimentPaths& into) const;  // writeSweep()'s files, into a staged folder
    // A split's pieces as the scorer sees them, each with its rows of `predictions` (the split's CSV rows).
    std::vector<ScoredStretch> stretches(int split, const std::map<std::string, Eigen::MatrixXf>* predictions) const;
    void ensureData();  // the takes' audio, read at the first training

    ExperimentFolder folder_;
    MetricOptions metrics_;
    int threads_ = 1;
    ModelSet models_;
    std::vector<std::string> audio_;
    AlphaSweepData data_;
    bool dataLoaded_ = false;
    std::array<MotionTrack, kSplitCount> truth_;  // each split's ground truth, as the experiment held it
    std::unique_ptr<WaveformEmbedder> pretrained_;
    bool pretrainedSaved_ = false;
    std::map<long, std::unique_ptr<AlphaResult>> results_;  // by alphaKey
    std::map<long, std::string> stale_;  // saved with another seed or config: why (trained again, replaced)
    std::map<long, std::string> rescored_;  // saved under another local-CCA fit: that fit's name
};

// Parses "0,0.25,0.5,1": every item a number in [0, 100]; InputError naming the item otherwise
// ("--alpha:item 2: 'x' is not a number"). Duplicates (to the thousandth) are dropped.
std::vector<double> parseAlphaList(const std::string& text, const std::string& what = "--alpha");

}  // namespace headmotion
