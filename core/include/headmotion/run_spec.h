// What a run is asked to do, below everything that runs it: the takes, the split and its roles,
// the fold rule of a cross-validation, the options (config, output folder, callbacks) and the
// cancellation. The folder model (experiment_dir.h), the pipeline's stages (pipeline.h), the
// experiment and k-fold runners (experiment.h) and the alpha sweep (alpha_sweep.h) all take these.
//
//   TakeSpec t = parseTake("a.wav:a.bvh");               // UsageError when malformed
//   SplitSpec s = parseSplit("kfold:6");  validateSplit(s, takes);
//   std::vector<FoldCut> cuts = foldCuts(6, 1, take, takes, frames, 2 * window, "a.wav");
//
// THE FOLD RULE (foldCuts, `--split kfold:K`):
//   fewer takes than K   every take is cut into K contiguous stretches in time, fold f
//                        (1..K) = frames [round(n(f-1)/K), round(nf/K)) of each take: each
//                        fold tests a stretch of every take, so a one-take corpus works.
//   K or more takes      whole takes, round-robin: take i is tested in fold (i mod K) + 1.
//   validation           15 % (kKfoldValidFraction) of each take's training part, one
//                        contiguous stretch: at the end of the take, or at its start when the
//                        test stretch reaches the end. Since the training part is split over at
//                        most two sides of the test stretch, one side always holds more than
//                        the 15 %, so validation never touches the test stretch.
//   the rest of the take is training (one or two pieces).
// Every frame of every take is tested exactly once. A test stretch shorter than two local-CCA
// windows (2 × metrics.window frames, what a chance distribution from circular shifts within
// the stretch needs) is an InputError naming the take and the largest K it allows.
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "headmotion/config.h"

namespace headmotion {

// The split roles, one home for their numbers and names.
inline constexpr int kTrain = 0, kValid = 1, kTest = 2, kSplitCount = 3;
const char* splitName(int split);
// "train" → 0, "valid" → 1, "test" → 2; UsageError naming the text otherwise.
int splitIndex(const std::string& name);

struct TakeSpec {
    std::string audio, motion, segments;  // segments optional ("" = VAD on the audio)
};
// "A.wav:M.bvh" or "A.wav:M.bvh:S.csv" (UsageError otherwise).
TakeSpec parseTake(const std::string& text);

struct SplitSpec {
    enum class Kind { Takes, Time, Kfold } kind = Kind::Time;
    std::vector<int> train, valid, test;          // take indices (Kind::Takes)
    double trainFraction = 0.7, validFraction = 0.15, testFraction = 0.15;  // Kind::Time
    int folds = 0;                                // Kind::Kfold: K (the fold rule above)
    int fold = 0;                                 // Kind::Kfold: 0 = the whole cross-validation;
                                                  // 1..K = one fold's ordinary run (experiment.h)
    std::string text;                             // as given
};
// "takes:0,1/2/3", "time:0.7,0.15,0.15" or "kfold:K" (integer K in 2..1000); UsageError naming
// the problem. validateSplit() checks indices against the take count.
SplitSpec parseSplit(const std::string& text);
void validateSplit(const SplitSpec& split, int takes);

inline constexpr double kKfoldValidFraction = 0.15;

// One contiguous stretch [start, end) of a take in split role `split` (kTrain, kValid, kTest);
// the pipeline's cut of a take into pieces (pipeline.h Cut) for every split kind.
struct FoldCut {
    int split = kTrain;
    Eigen::Index start = 0, end = 0;
};

// The stretches of take `take` (of `takes`, `frames` long, audio `name` for messages) in fold
// `fold` (1..folds), in time order. Empty pieces are left out. InputError when the take's test
// stretch has fewer than `minTestFrames` frames, UsageError for folds < 2 or fold outside 1..K.
std::vector<FoldCut> foldCuts(int folds, int fold, int take, int takes, Eigen::Index frames, Eigen::Index minTestFrames,
                              const std::string& name);

// Ctrl-C: the run stopped at the cancel flag; nothing was written to outDir.
class Cancelled : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct ExperimentOptions {
    std::vector<TakeSpec> takes;
    SplitSpec split;
    ExperimentConfig config;                        // already with --alpha/--seed/--quick applied
    std::string outDir;
    std::string commandLine;                        // recorded in the report and log
    const std::atomic<bool>* cancel = nullptr;      // checked between batches and stages
    std::function<void(const std::string&)> progress;  // one-line status (stage, epoch, loss, CCA, time left)
    std::function<void(const std::string&)> log;       // every log line (also written to log.txt)
    std::function<void(const std::string&)> warning;   // what the user should see (e.g. audio and motion lengths differ)
};

}  // namespace headmotion
