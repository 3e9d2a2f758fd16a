// The paper's objective metrics (section 3.3) with the statistics that make them readable:
// NMSE, SD of rotation and of its velocity (Figure 2), local CCA with a 95 % bootstrap interval
// over windows, a chance distribution from circular shifts with p-values, and the
// chance-corrected score for speech features (Table 1). Local CCA itself is headmotion/cca.h.
//
//   MetricOptions o;                                       // window 300, hop 300, 1 component
//   Nmse e = nmse(pred, truth, speaking);                  // e.perAxis(0..2), e.mean
//   MotionSd s = sd(truth, speaking);                      // s.sd (rad), s.sdVelocity (rad/s)
//   LocalCcaSummary l = localCcaSummary(pred, truth, speaking, o);  // l.mean in [l.low, l.high]
//   ChanceDistribution c = chanceDistribution(truth, speaking, o);  // c.mean, c.p95, c.values
//   double p = pValue(c, l.mean);                          // (1 + #{chance >= score}) / (1 + n)
//   ChanceCorrected t = chanceCorrectedLocalCca(mfcc39, truth, speaking, o);  // t.corrected
//   std::string text = describeOptions(o);                 // one paragraph for report tables
//
// Conventions: frames are COLUMNS; motion is 3 × N radians (rx, ry, rz) at o.frameRate
// (100 Hz); a mask has one entry per frame, nonzero = evaluate the frame (e.g. speaking); an
// empty mask means every frame. Exact definitions:
//   NMSE(axis)  = mean over masked frames of (pred − truth)² / population variance of truth
//                 over the same frames (so predicting the constant mean scores exactly 1);
//                 NaN for an axis whose truth is constant there. mean = mean over the axes.
//   SD(axis)    = population SD over masked frames, in radians.
//   SD velocity = population SD of (x[t+1] − x[t])·frameRate over pairs t, t+1 that are
//                 BOTH masked, in rad/s (per-frame difference × 100 at 100 Hz).
//   local CCA   = mean over windows of `window` frames every `hop` frames (cca.h localCca) of
//                 the window's score, by `fit`: kWindow, the mean of the first `components`
//                 canonical correlations of a CCA of the window; kSequence and kTrain, the mean
//                 over the first `components` canonical pairs fitted once (on the stretch, on
//                 the training split) of the signed Pearson r of the projected signals in the
//                 window. Masked-out frames are dropped inside each window, windows with too few
//                 frames are skipped (the same windows under every fit).
//   interval    = percentile bootstrap: `bootstrap` resamples (with replacement) of the
//                 per-window scores, the 2.5th and 97.5th percentiles of their means.
//   chance      = local CCA between the ground truth and circular shifts of it (or of another
//                 track of the same length), shift s in [window, N − window] so that no window
//                 meets its own true time; the shifted track is used at all its frames and the
//                 mask stays that of the time axis, so the chance windows hold exactly the
//                 frames the systems are scored on. Shifts are distinct, drawn with `seed`.
//   p-value     = (1 + number of chance values ≥ score) / (1 + number of chance values).
//   chance-corrected score (Table 1) = local CCA(feature, motion) − mean over the shifts of
//                 local CCA(feature, shifted motion). Per-window CCA of a d-dimensional feature
//                 against 3-d motion grows with d even without any relation (300 frames, 100
//                 dims: about 0.62 for white noise
//                 against smooth motion, measured), so raw Table-1 numbers rank features by
//                 dimension; the shifted baseline has the same dimension, frames and
//                 smoothness, and removes that bias. 0 = no better than chance.
// Percentiles use linear interpolation between order statistics (numpy's default).
// Random draws come from seed.h's Rng (its own streams of `seed`), so the same seed gives the
// same numbers on every platform. Mismatched shapes, wrong mask lengths, non-finite values in
// evaluated frames and bad options throw InputError ("<metric>:<place>: <what>").
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "headmotion/frame_mask.h"
#include "headmotion/frame_rate.h"

namespace headmotion {

// Where local CCA's canonical pair comes from (docs/pipeline.md "Local CCA: three definitions"):
//   kWindow    refitted in every window; the score is its first canonical correlation(s), ≥ 0
//   kSequence  fitted once on the scored stretch's masked frames; the score is the signed
//              Pearson r of the two projected signals in each window (cca.h's projection)
//   kTrain     fitted on the training split (pooled.h: Stretch::training) and applied unchanged
//              to the stretch scored, so a test score is out of sample
enum class LocalCcaFit { kWindow, kSequence, kTrain };
constexpr LocalCcaFit kLocalCcaFits[] = {LocalCcaFit::kWindow, LocalCcaFit::kSequence, LocalCcaFit::kTrain};
const char* localCcaFitName(LocalCcaFit fit);  // "window", "sequence", "train"
const char* localCcaFitMeaning(LocalCcaFit fit);  // one phrase, e.g. "a CCA refitted in every window"
// InputError naming `where` (a config key or an option) for anything but the three names.
LocalCcaFit parseLocalCcaFit(const std::string& text, const std::string& where);

// A canonical pair fitted once: xᵀ·xWeights.col(k) against yᵀ·yWeights.col(k), k < components.
struct LocalCcaPair {
    Eigen::MatrixXd xWeights;  // dimX × k
    Eigen::MatrixXd yWeights;  // dimY × k
};

struct MetricOptions {
    int window = 300;      // local CCA window, frames (3 s at 100 Hz, the paper's)
    int hop = 300;         // frames between window starts (300 = non-overlapping)
    int components = 1;    // canonical correlations averaged per window (1 = the first)
    double reg = 1e-6;     // relative ridge of cca.h (reg·trace(C)/d added to each covariance)
    int bootstrap = 1000;  // bootstrap resamples for the 95 % interval
    int shifts = 20;       // circular shifts in the chance distribution / correction
    uint64_t seed = 1;     // bootstrap and shift draws
    LocalCcaFit fit = LocalCcaFit::kSequence;  // where local CCA's canonical pair comes from (docs/pipeline.md)
    // Hz, for velocity in rad/s and times in the description. An option, not kFrameRate itself,
    // because these functions score any track (metrics know nothing of where it came from).
    double frameRate = kFrameRate;
};

// One paragraph saying what every option means, for report tables and exports.
std::string describeOptions(const MetricOptions& options);
// The same as name/value pairs (window, hop, components, reg, bootstrap, shifts, seed,
// frame_rate, interval, chance_shift_range), e.g. for config.json.
std::vector<std::pair<std::string, std::string>> optionPairs(const MetricOptions& options);
// InputError naming the field if an option is out of range.
void validateOptions(const MetricOptions& options);

struct Nmse {
    Eigen::VectorXd perAxis;  // one per row (rx, ry, rz)
    double mean = 0;          // mean of perAxis
    long frames = 0;          // frames evaluated
};
Nmse nmse(const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& truth, const FrameMask& mask = {});

struct MotionSd {
    Eigen::VectorXd sd;          // per axis, radians
    Eigen::VectorXd sdVelocity;  // per axis, rad/s (first difference × frameRate)
    long frames = 0;             // masked frames
    long velocityPairs = 0;      // consecutive masked pairs
};
MotionSd sd(const Eigen::MatrixXd& track, const FrameMask& mask = {}, double frameRate = kFrameRate);

struct Interval {
    double low = 0, high = 0;
};
// Percentile bootstrap interval of the mean of `values` (NaN entries ignored): `resamples`
// means of resamples with replacement, their (1−level)/2 and (1+level)/2 percentiles.
// One value gives [v, v]; none gives NaN.
Interval bootstrapInterval(const std::vector<double>& values, int resamples, uint64_t seed, double level = 0.95);

struct LocalCcaSummary {
    double mean = 0;                  // mean over evaluated windows; NaN if none
    double low = 0, high = 0;         // 95 % bootstrap interval of the mean
    std::vector<double> windowScores;
    std::vector<long> windowStarts;   // first frame of each evaluated window
    int windowsSkipped = 0;           // windows with too few masked frames
};
// Under kTrain `pair` is the pair fitted on the training split (required: InputError without);
// under kSequence the pair is fitted here on the masked frames of x and y; kWindow fits none.
LocalCcaSummary localCcaSummary(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask,
                                const MetricOptions& options = {}, const LocalCcaPair* pair = nullptr);
// cca() of the masked frames of x and y (options.components pairs, ridge options.reg): the
// pair kSequence applies to its own stretch and kTrain fits on the training split.
LocalCcaPair fitLocalCcaPair(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask,
                             const MetricOptions& options);

// Table 2's scores of one prediction against the ground truth over the masked frames: NMSE
// (mean over the axes), local CCA with its bootstrap interval, and the global CCA (first
// canonical correlation over all masked frames, ridge options.reg; NaN under 8 frames).
// Every part that shows these numbers (report, viewer, alpha sweep) computes them here.
struct PredictionScore {
    double nmse = 0, localCca = 0, low = 0, high = 0, globalCca = 0;
    int windows = 0;
    LocalCcaSummary local;
};
PredictionScore scorePrediction(const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& truth, const FrameMask& mask,
                                const MetricOptions& options, const LocalCcaPair* pair = nullptr);

// The first canonical correlation of x and y over the masked frames (ridge `reg`); NaN under 8.
double globalCca(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask, double reg);

// Column t of the result is column (t − shift) mod N of `track`.
Eigen::MatrixXd circularShift(const Eigen::MatrixXd& track, long shift);

// `options.shifts` distinct seeded shifts in [window, frames − window], ascending; all of them
// if the range holds fewer. InputError if frames < 2·window (no shift avoids overlap).
std::vector<long> chanceShifts(long frames, const MetricOptions& options);

struct ChanceDistribution {
    std::vector<long> shifts;
    std::vector<double> values;  // local CCA for each shift
    double mean = 0;
    double p95 = 0;              // 95th percentile of values
};
// Local CCA between `truth` and circular shifts of `other` (nullptr: of `truth` itself). Under
// kSequence each shifted pair fits its own canonical pair; kTrain needs the training split's
// shifts too, so it is pooled.h's alone (InputError here).
ChanceDistribution chanceDistribution(const Eigen::MatrixXd& truth, const FrameMask& mask, const MetricOptions& options = {},
                                      const Eigen::MatrixXd* other = nullptr);
// (1 + #{values ≥ score}) / (1 + n); NaN for a NaN score.
double pValue(const ChanceDistribution& chance, double score);
// The q-quantile (0..1) of `values` with the interpolation above; NaN for none.
double percentile(std::vector<double> values, double q);

struct ChanceCorrected {
    double raw = 0;          // local CCA(feature, motion)
    double shiftedMean = 0;  // mean local CCA(feature, shifted motion)
    double corrected = 0;    // raw − shiftedMean
    std::vector<long> shifts;
    std::vector<double> shifted;  // one per shift
};
// Under kTrain: pooled.h's alone, as chanceDistribution.
ChanceCorrected chanceCorrectedLocalCca(const Eigen::MatrixXd& feature, const Eigen::MatrixXd& motion,
                                        const FrameMask& mask, const MetricOptions& options = {});
// Float features (as the feature extractors return them) are promoted to double.
ChanceCorrected chanceCorrectedLocalCca(const Eigen::MatrixXf& feature, const Eigen::MatrixXd& motion,
                                        const FrameMask& mask, const MetricOptions& options = {});

}  // namespace headmotion
