// How far the head motion lags the speech: for each speech feature and rotation axis, the
// correlation between the feature at frame t and the motion at frame t + L, for L from -max to
// +max in 10 ms frames, over speaking frames, with a chance band from circular shifts of the
// motion. Positive L: the motion follows the speech.
//
//   LagInput in = lagInput(speech.analysis, head, speaking);   // energy, lf0 and MFCC-39
//   std::vector<LagCurve> curves = lagAnalysis(in, {});       // 3 features x 3 axes
//   curves[0].peakLagMs(), curves[0].peakR()
//
// By default both series are prewhitened by first differences (LagOptions::prewhiten).
// Features: "energy" (the frame's log energy, ln(1e-6 + mean x^2) of the 25 ms frame), "f0"
// (ln F0 on voiced frames only), "mfcc" (MFCC-39; its first canonical correlation with the
// axis, i.e. the multiple correlation, >= 0). r is Pearson's for the 1-d features.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "headmotion/audio.h"

namespace headmotion {

struct LagOptions {
    double maxLagSeconds = 1.0;   // lags from -max to +max
    int shifts = 20;              // circular shifts of the motion for the chance band
    double minShiftSeconds = 2.0; // a shift moves the motion at least this far (both ways)
    uint64_t seed = 1;            // the shifts' draw (seedFor(seed, tag))
    // Correlate frame-to-frame changes (first differences) of feature and motion, not their
    // levels: the textbook prewhitening before a cross-correlation (Box & Jenkins). Smooth
    // signals' own autocorrelation otherwise smears and shifts the peak: on a synth corpus
    // whose pitch is a 100 ms low-pass of the energy 200 ms later, levels peak at +230 ms
    // (energy) and +240 ms (MFCC), changes at +200 ms exactly (+0 ms for no delay), with a
    // chance band 5 times narrower. r is then the correlation of the changes.
    bool prewhiten = true;
};

// One feature's frames (d x N at 100 Hz) and which of them count (speaking, and voiced for f0).
struct LagFeature {
    std::string name;
    Eigen::MatrixXd values;
    std::vector<uint8_t> use;
};

struct LagInput {
    std::vector<LagFeature> features;
    Eigen::Matrix3Xd motion;      // rx, ry, rz per frame, the same 100 Hz frames
    std::vector<uint8_t> valid;   // per motion frame
};

// The named features ("energy", "f0", "mfcc") of a mono 4 kHz signal, used on `speaking`
// frames, paired with `motion` (cut to the shorter of the two). std::invalid_argument for an
// unknown name.
LagInput lagInput(const Signal& mono4k, const Eigen::Matrix3Xd& motion, const std::vector<uint8_t>& valid,
                  const std::vector<uint8_t>& speaking, const std::vector<std::string>& features = {"energy", "f0", "mfcc"});

struct LagCurve {
    std::string feature, axis;        // axis: "rx", "ry" or "rz"
    std::vector<int> lagFrames;       // -max .. +max
    std::vector<double> r;            // per lag; NaN where fewer than 50 frames pair up
    double chanceLow = 0, chanceHigh = 0;  // 2.5th and 97.5th percentiles over shifts and lags
    // The 95th percentile over shifts of the largest |r| over lags (the chance grid's, every
    // 50 ms): what the peak must clear when all lags are tested at once (the pointwise band above
    // is cleared somewhere by chance on most curves).
    double chancePeak = 0;
    int peak = 0;                     // index of the largest |r| (r for mfcc)
    bool peakClearsChance() const { return std::abs(peakR()) > chancePeak; }
    double peakLagMs() const { return 10.0 * lagFrames[std::size_t(peak)]; }
    double peakR() const { return r[std::size_t(peak)]; }
};

// A curve per feature and axis, in the input's feature order, then rx, ry, rz.
std::vector<LagCurve> lagAnalysis(const LagInput& input, const LagOptions& options = {});

// Appends `part` to `all` after `gapFrames` unused frames, so that no lag up to the gap pairs
// frames of two takes (the training split of several takes is analysed as one input).
void appendLagInput(LagInput& all, const LagInput& part, int gapFrames);

// feature,axis,lag_ms,r,chance_low,chance_high, a row per lag (atomically).
void writeLagCsv(const std::string& path, const std::vector<LagCurve>& curves);
// "energy rx: peak r = +0.580 at +200 ms (chance 95%: -0.025 .. +0.027; chance peak 0.041: clears it)"
std::string describe(const LagCurve& curve);

}  // namespace headmotion
