// Metrics over several stretches scored each on its own and pooled window by window: the pieces
// of a split (one per take, or the cross-validation's folds), where no local-CCA window may
// straddle the boundary between two takes or two folds. The pipeline's scorer (pipeline.h)
// computes every table's numbers here.
//
//   std::vector<Stretch> s = {{&predA, &truthA, &maskA}, {&predB, &truthB, &maskB}};
//   LocalCcaSummary l = pooledLocalCca(s, o);      // windows of A, then of B; one bootstrap
//   ChanceDistribution c = pooledChance(s, o);     // x ignored: truth against its own shifts
//   ChanceCorrected t = pooledChanceCorrected(s, o);  // x = the feature (Table 1)
//
// Definitions (metrics.h for one stretch; with one stretch each function returns metrics.h's
// function of that stretch, so the numbers are its own bit for bit):
//   pooled local CCA   the windows of metrics.h laid in each stretch separately, their scores
//                      concatenated in stretch order; mean over all of them; the bootstrap
//                      interval resamples the pooled scores (options.bootstrap, options.seed).
//                      windowStarts are frames of the stretches laid end to end.
//   pooled chance      each stretch draws its own shifts (chanceShifts of its length and the
//                      seed); draw i's value is the mean over every window of every stretch of
//                      local CCA(shift_i(truth), truth) within that stretch: the windows pooled
//                      as the score is. The draw count is the smallest stretch's; shifts are
//                      those of the first stretch (for the record; each stretch used its own).
//   pooled chance-corrected   the feature's pooled local CCA minus the mean over draws of the
//                      pooled local CCA(feature, shift_i(motion)), shifts as above.
// Under kTrain (metrics.h LocalCcaFit) the pair of a stretch is fitLocalCcaPair of its training
// stretches laid end to end (masked frames only); chance draw i fits its pair on the training
// stretches paired with their own i-th shift the same way (shifted truth against truth; the
// feature against shifted motion for Table 1) and applies it to the scored stretches' i-th
// shift, so every chance value is out of sample as the score is. Training stretches shorter than
// two windows have no shift and stay out of those fits (InputError if none is left); the draw
// count is then also bounded by the training stretches' counts.
// A stretch shorter than two windows has no shift: InputError, as chanceShifts.
#pragma once
#include <vector>

#include "headmotion/metrics.h"

namespace headmotion {

struct Stretch {
    const Eigen::MatrixXd* x = nullptr;      // prediction or feature (frames are columns)
    const Eigen::MatrixXd* truth = nullptr;  // 3 × n motion
    const FrameMask* mask = nullptr;         // n (empty: every frame)
    // Under LocalCcaFit::kTrain: the training split's stretches of the same system (or feature)
    // that this stretch's canonical pair is fitted on; stretches pointing at the same list share
    // one fit. Required under kTrain (InputError without), unused otherwise.
    const std::vector<Stretch>* training = nullptr;
};

LocalCcaSummary pooledLocalCca(const std::vector<Stretch>& stretches, const MetricOptions& options);
ChanceDistribution pooledChance(const std::vector<Stretch>& stretches, const MetricOptions& options);
ChanceCorrected pooledChanceCorrected(const std::vector<Stretch>& stretches, const MetricOptions& options);

// The pair kTrain fits on a list of training stretches: fitLocalCcaPair of their masked frames
// laid end to end (e.g. for a sliding curve scored as the table is).
LocalCcaPair fitLocalCcaPair(const std::vector<Stretch>& training, const MetricOptions& options);

// Table 2's scores of the pooled stretches: NMSE and global CCA over all their frames, local
// CCA pooled as above (scorePrediction's numbers for one stretch).
PredictionScore pooledScore(const std::vector<Stretch>& stretches, const MetricOptions& options);

// The SD of x (truth ignored) over the pooled frames; velocity pairs stay inside a stretch.
MotionSd pooledSd(const std::vector<Stretch>& stretches, double frameRate);

}  // namespace headmotion
