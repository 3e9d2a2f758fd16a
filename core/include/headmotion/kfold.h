// Cross-validation, `--split kfold:K`: the one home of the fold rule and of the run that trains
// K times and pools the folds' test stretches.
//
// THE FOLD RULE (foldCuts):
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
//
// THE RUN (runKfoldExperiment, called by runExperiment for split.fold == 0): fold k is an
// ordinary experiment with the pieces above, written as a complete folder DIR/folds/fold<k>/
// (its own models, tables, report; the viewer, render and the alpha sweep open it as any
// experiment: each fold's test stretch with the models that never saw it). DIR itself holds
// the pooled result:
//   config.json        the "data" pieces are the folds' test stretches in time order (take,
//                      start), each with "fold": k; no train/valid pieces
//   groundtruth_test.csv, predictions/<system>_test.csv   those pieces' rows, each predicted
//                      by its own fold's models: everything that reads a test split works
//   table2.csv         pooled rows (split "test", take empty; a row per take when the takes
//                      are several) and per-fold rows (split "fold1" … "foldK")
//   table1.csv         the same for the speech features (W features from each fold's own AE
//                      and CCCAE)
//   chance.csv         "test" pooled (shift = the draw number: the i-th shift of every
//                      stretch), "fold<k>" with the fold's own shifts
//   sd.csv, figures/, report.md   the pooled numbers
//   no models/         a cross-validation has K models; they are in folds/fold<k>/models
// POOLING (the pipeline's scorer, pipeline.h, over pooled.h): local-CCA windows are laid in each test piece on its own, so none
// straddles a fold (or take) boundary, and the pooled mean, bootstrap interval and window count
// are over all of them; the chance value of draw i pools, window by window, the i-th circular
// shift within every piece; NMSE and global CCA are over all pooled frames. A fold's row pools
// that fold's pieces the same way, so the pooled windows are the sum of the folds'.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "headmotion/experiment.h"
#include "headmotion/experiment_dir.h"

namespace headmotion {

inline constexpr double kKfoldValidFraction = 0.15;

// One contiguous stretch [start, end) of a take in split role `split` (kTrain, kValid, kTest);
// the pipeline's cut of a take into pieces (pipeline.h Cut) for every split kind.
struct FoldCut {
    int split = kTrain;
    Eigen::Index start = 0, end = 0;
};

// "kfold:K" (the text starts with "kfold:"): K a whole number in 2..1000, else UsageError.
SplitSpec parseKfoldSplit(const std::string& text);

// The stretches of take `take` (of `takes`, `frames` long, audio `name` for messages) in fold
// `fold` (1..folds), in time order. Empty pieces are left out. InputError when the take's test
// stretch has fewer than `minTestFrames` frames, UsageError for folds < 2 or fold outside 1..K.
std::vector<FoldCut> foldCuts(int folds, int fold, int take, int takes, Eigen::Index frames, Eigen::Index minTestFrames,
                              const std::string& name);

// The whole cross-validation (see above); options.split.kind == Kfold, fold == 0.
ExperimentResults runKfoldExperiment(const ExperimentOptions& options);

}  // namespace headmotion
