// Retraining the CCCAE and its regressor for another alpha, warm-started from the last weights,
// with every finished alpha kept in memory (the GUI's alpha slider; no GL, no threads here: the
// caller runs retrain() in its own worker).
//
//   RetrainData data = loadRetrainData("out/experiment");          // take audio + groundtruth_*.csv
//   Retrainer r(loadModels("out/experiment/models"), std::move(data), loadConfig(".../config.json"));
//   RetrainHooks h;  h.cancel = &flag;  h.onSnapshot = [](const RetrainSnapshot& s) { ... };
//   RetrainResult res = r.retrain(0.5, 10, h);      // cached per (alpha, epochs)
//   res.predictions.at("cccae"), .at("cccae_pf")    // 3 × n radians of the shown split
//
// What a retrain does: the CCCAE is fine-tuned on the new alpha starting from the current
// embedder's weights (no pre-training: trainEmbedder with `pretrained` = the current one), the
// cccae regressor is re-fitted on the new W_CCCAE starting from its current weights (no
// layer-wise pre-training), each for `epochs` epochs at most (early stopping as configured).
// After every regressor epoch a snapshot with the predictions of the current weights is
// reported, so a display can follow. Predictions are made per piece of the shown split exactly
// as the experiment does (regression on each piece, then the post-filter), so the loaded
// models reproduce predictions/cccae_<split>.csv.
//
// The data come from the experiment folder itself: groundtruth_{train,valid,test}.csv give each
// piece's motion (radians, 100 Hz), speaking mask and take; the piece's first frame in its take
// is the sum of the lengths of the same take's pieces in the earlier splits (true for both
// time and takes splits). The audio of each take (waveform frames) is the one file the folder
// does not hold: experimentTakeAudio() reads config.json "data": {"takes": [{"audio": ...}]} (as
// runExperiment records it) or a top-level "takes" ([{"audio": ...}] or ["a.wav", ...]), else the
// "take K: AUDIO + MOTION: ..." lines of log.txt (experiments from before that record).
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/metrics.h"
#include "headmotion/models.h"

namespace headmotion {

struct RetrainPiece {
    int take = 0;
    int split = 0;                 // 0 train, 1 valid, 2 test
    Eigen::Index start = 0;        // first frame in the take
    Eigen::MatrixXf waveform;      // 100 × n raw frames
    Eigen::MatrixXf motion;        // 3 × n radians
    FrameMask speaking;            // n
};

struct RetrainData {
    std::vector<RetrainPiece> pieces;
    std::vector<std::string> audio;  // per take
};

// The pieces of every split from the folder, with each take's waveform frames;
// `audio` (index = take, "" = as recorded) overrides the takes' recorded audio. InputError
// naming the file for a missing/corrupt ground truth or audio, or audio too short for the
// motion it should cover.
RetrainData loadRetrainData(const ExperimentFolder& folder, const std::vector<std::string>& audio = {});

struct RetrainSnapshot {
    double alpha = 0;
    int epochs = 0;                // asked for
    std::string stage;             // "CCCAE" or "regression"
    int epoch = 0, maxEpochs = 0;  // within the stage
    double trainLoss = 0, cca = 0; // cca: the CCCAE's batch deep-CCA (NaN in the regression stage)
    std::map<std::string, Eigen::MatrixXf> predictions;  // only in the regression stage
};

struct RetrainHooks {
    int threads = 1;                                   // keep a core free for the window
    const std::atomic<bool>* cancel = nullptr;         // checked between batches
    std::function<void(const RetrainSnapshot&)> onSnapshot;  // after every epoch of either stage
};

struct RetrainResult {
    double alpha = 0;
    int epochs = 0;
    bool cancelled = false;        // stopped at the flag: not cached, the warm start is unchanged
    bool fromCache = false;
    WaveformEmbedder embedder;
    ContextRegressor regressor;
    std::map<std::string, Eigen::MatrixXf> predictions;  // "cccae", "cccae_pf" (with a post-filter)
};

class Retrainer {
public:
    // `models` needs the "cccae" embedder and regressor; `split` is the split shown.
    // The loaded models are the first cache entry (their alpha, any epochs).
    Retrainer(ModelSet models, RetrainData data, ExperimentConfig config, const std::string& split = "test");

    // A cached result for (alpha, epochs), or nullptr; safe to call while retrain() runs.
    const RetrainResult* cached(double alpha, int epochs) const;
    // From the cache, or trained from the last finished weights (blocking; call from a worker).
    RetrainResult retrain(double alpha, int epochs, const RetrainHooks& hooks = {});
    // The weights the next retrain starts from (the last finished, initially the loaded).
    const RetrainResult& warmStart() const { return *last_; }
    double loadedAlpha() const { return loadedAlpha_; }
    std::size_t cacheSize() const;

    // The cccae predictions (and post-filtered) of the shown split for these weights.
    std::map<std::string, Eigen::MatrixXf> predict(const WaveformEmbedder& e, const ContextRegressor& r, int threads) const;

private:
    static long key(double alpha, int epochs);
    ModelSet models_;
    RetrainData data_;
    ExperimentConfig config_;
    int split_ = 2;
    double loadedAlpha_ = 0;
    mutable std::mutex mutex_;
    std::map<long, RetrainResult> cache_;  // node-based: pointers stay valid
    const RetrainResult* last_ = nullptr;
};

}  // namespace headmotion
