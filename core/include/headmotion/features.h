// Speech features at 100 frames/s on the mono 4 kHz analysis signal (loadSpeech(path).analysis).
//
// Framing (all sets): 25 ms windows = 100 samples, 10 ms shift = 40 samples. Frame t is the
// window centred on sample t*40, i.e. samples [t*40 - 50, t*40 + 50), zero outside the signal:
// exactly what `sptk frame -l 100 -p 40` emits (its default "centre start"). The frame count is
// ceil(samples / 40), the same as SPTK's, and frame t sits at time t/100 s, so it lines up with
// 100 Hz motion frames. Matrices have frames as COLUMNS (dims x frames), float.
//
//   waveformFrames  100 x N  the raw samples of each frame, in [-1, 1]
//   mfcc39           39 x N  SPTK 3.9 `mfcc -E` (12 mel-cepstra c1..c12, then log energy) + delta
//                            + delta-delta from `sptk delta -d -0.5 0 0.5 -d 1 -2 1`
//   fbank27          27 x N  26 log mel filter-bank channels (SPTK's filterbank) + log energy
//   f0e6              6 x N  [lf0, energy, d_lf0, d_energy, dd_lf0, dd_energy] (see F0Config)
//
// SPTK compatibility (checked against the binary in tests/test_features.cpp): `sptk mfcc` is fed
// 16-bit-scaled floats, so our [-1, 1] samples are multiplied by MfccConfig::sampleScale (32768)
// first. Per frame it then does, in double precision:
//   energy = log(sum x^2) of the raw frame (SPTK writes -1e10 when the sum is 0; see energyFloor);
//   pre-emphasis y[0] = (1-a) x[0], y[i] = x[i] - a x[i-1] (a = 0.97), restarted in every frame;
//   Hamming window 0.54 - 0.46 cos(2 pi i / (l-1)), unnormalised (mfcc applies it itself: the
//   pipeline has no separate `sptk window` stage);
//   FFT of length 128 (smallest power of two > 100), MAGNITUDE spectrum of bins 1..63 (DC and
//   Nyquist are left out);
//   SPTK's own mel filterbank: mel(f) = 1127.01048 ln(1 + f/700), channel edges at
//   (k+1)/(n+1) * mel(fs/2), each bin split linearly between its two neighbouring channels;
//   log(max(channel, 1)) (the -e floor);
//   orthonormal DCT-II of the n log channels, coefficients 1..12, liftered by
//   1 + (22/2) sin(pi k / 22).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/audio.h"
#include "headmotion/frame_rate.h"

namespace headmotion {

constexpr int kFrameLength = 100;  // samples at 4 kHz = 25 ms
constexpr int kFrameShift = kAnalysisRate / kFrameRate;  // samples at 4 kHz = 10 ms (40)

// ceil(samples / 40): the number of frames SPTK's `frame -l 100 -p 40` gives.
int frameCount(std::size_t samples);

// 100 x frameCount: the raw samples of each frame (zero padded at the edges).
// The signal must be mono at 4000 Hz (std::invalid_argument otherwise, as for every function
// below that takes a Signal).
Eigen::MatrixXf waveformFrames(const Signal& mono4k);

// G.711's mu-law curve applied to every sample: sign(x) ln(1 + mu |x|) / ln(1 + mu), x clamped to
// [-1, 1]; mu = 0 returns x unchanged. The CCCAE's input (CccaeConfig::muLaw, README): it
// compresses the 40 dB between quiet and loud speech so that a tanh layer sees quiet frames too.
Eigen::MatrixXf muLaw(const Eigen::MatrixXf& samples, double mu);

struct MfccConfig {
    int order = 12;             // sptk mfcc -m: cepstra c1..c<order>
    int channels = 20;          // -n: mel channels (fbank27 uses 26)
    double preEmphasis = 0.97;  // -a
    int lifter = 22;            // -c (0 = no liftering)
    double floor = 1.0;         // -e: filterbank floor before the log
    bool hamming = true;        // -w 0 (false = -w 1, no window)
    int fftLength = 0;          // -L; 0 = smallest power of two > 100 (= 128)
    double sampleScale = 32768.0;  // [-1, 1] floats -> SPTK's 16-bit-scaled input
    // Energy = log(max(sum x^2, energyFloor)). SPTK itself has no floor and writes -1e10 for an
    // all-zero frame (digital silence), which would wreck normalisation and deltas; our default
    // floor of 1 (one 16-bit LSB squared, the same unit as -e) gives 0 there instead. 0 = SPTK's
    // behaviour exactly (-1e10 when the sum is 0).
    double energyFloor = 1.0;
    // Delta windows as in `sptk delta -d ...`: each odd-length, centred.
    std::vector<std::vector<double>> deltaWindows = {{-0.5, 0.0, 0.5}, {1.0, -2.0, 1.0}};
};

// (order + 1) x N: c1..c<order>, log energy: what `sptk mfcc -E` writes per frame.
Eigen::MatrixXf mfccStatic(const Signal& mono4k, const MfccConfig& config = {});
// 39 x N: mfccStatic, then its deltas for each window in config.deltaWindows.
Eigen::MatrixXf mfcc39(const Signal& mono4k, const MfccConfig& config = {});
// 27 x N: log mel channels 1..26 (config.channels is overridden to 26), then log energy.
Eigen::MatrixXf fbank27(const Signal& mono4k, const MfccConfig& config = {});

// SPTK-`delta`-compatible dynamic features: for each window w (odd length 2L+1) row block
// d[t] = sum_j w[j] * x[t + j - L], with frames outside the sequence replaced by the nearest
// edge frame (that is what `sptk delta -d` does). Returns (rows * windows.size()) x cols: all
// dims for the first window, then for the second, ... (the statics are NOT included).
// std::invalid_argument for an empty or even-length window.
Eigen::MatrixXf deltas(const Eigen::MatrixXf& statics,
                       const std::vector<std::vector<double>>& windows = {{-0.5, 0.0, 0.5},
                                                                          {1.0, -2.0, 1.0}});

// ---- F0 ------------------------------------------------------------------------------------
// Our tracker: normalised cross-correlation (NCCF) candidates + a Viterbi path, like RAPT
// (Talkin 1995), run directly on the 4 kHz signal with parabolic interpolation of the NCCF peak
// for sub-sample lag. Why this and not YIN: the DP over candidates is what keeps RAPT free of
// octave jumps and gives clean voicing decisions, and we are checked against RAPT (`sptk pitch
// -a 0`); the NCCF is cheap at 4 kHz (10..50 lags). Thresholds and costs are here:
struct F0Config {
    double minF0 = 60.0;         // Hz (lowest lag searched)
    double maxF0 = 500.0;        // Hz (expressive female speech passes 400)
    double windowSeconds = 0.0075;  // NCCF correlation window (RAPT's 7.5 ms)
    double candidateThreshold = 0.3;  // NCCF peaks below this are not voiced candidates
    int maxCandidates = 8;       // voiced candidates per frame
    double lagWeight = 0.3;      // RAPT's lag_weight: bias toward short lags (against halving)
    double freqWeight = 1.0;     // cost per |ln(f1/f2)| between consecutive voiced frames
    double transitionCost = 0.005;  // fixed cost of a voiced <-> unvoiced switch
    double amplitudeWeight = 0.1;   // extra onset/offset preference from energy change
    double voiceBias = 0.0;      // added to the unvoiced cost (> 0 favours voiced)
    double silenceDb = 40.0;     // frames this far below the take's 99th-percentile rms are
                                 // forced unvoiced (no pitch in silence)
    // f0e6's static pitch feature.
    enum class PitchFeature { LogF0, VoicingProbability } pitchFeature = PitchFeature::LogF0;
    int smoothFrames = 10;       // moving average length (paper: 10 frames)
};

// Frame t is centred on sample t*40 like every other set. (`sptk pitch -p 40`'s frame t starts
// its analysis span at t*40, so it lines up with our frame t+1.)
struct F0Track {
    std::vector<float> f0;       // Hz per frame, 0 = unvoiced
    std::vector<float> voicing;  // [0, 1]: the frame's best NCCF peak (openSMILE-like voiceProb)
};

F0Track trackF0(const Signal& mono4k, const F0Config& config = {});

// 6 x N: [lf0, energy, d_lf0, d_energy, dd_lf0, dd_energy].
//   lf0: ln(F0 in Hz), linearly interpolated through unvoiced stretches (held at the ends; all
//        unvoiced gives 0); with PitchFeature::VoicingProbability the voicing track instead.
//   energy: the MFCC log energy (log sum x^2 of the 16-bit-scaled frame, floor 1).
//   Both are smoothed with a centred moving average of smoothFrames frames (t-5..t+4 for 10;
//   shorter at the edges), then deltas with the MfccConfig windows (paper: "6 dimensions with
//   delta and delta delta").
Eigen::MatrixXf f0e6(const Signal& mono4k, const F0Config& config = {});

// ---- sets, names, normalisation --------------------------------------------------------------
enum class FeatureSet { Waveform, Mfcc, Fbank, F0e };

// "waveform" | "mfcc" | "fbank" | "f0e"; UsageError otherwise.
FeatureSet parseFeatureSet(const std::string& name);
std::string featureSetName(FeatureSet set);
// One name per row, for CSV headers: w0..w99; c1..c12,energy,d_c1..,d_energy,dd_c1..,dd_energy;
// fb1..fb26,energy; lf0,energy,d_lf0,d_energy,dd_lf0,dd_energy.
std::vector<std::string> featureNames(FeatureSet set);
// The set with default configs.
Eigen::MatrixXf computeFeatures(FeatureSet set, const Signal& mono4k);

// Per-dimension mean/variance normalisation: apply(x) = (x - mean) * scale, scale = 1/sd.
// Statistics come only from the frames whose useFrame entry is non-zero (the training split's
// speaking frames); an empty useFrame means all frames. A constant dimension (sd ~ 0) gets
// scale 1, so it maps to 0, never NaN. std::invalid_argument if useFrame has the wrong size or
// selects no frame.
struct Normaliser {
    Eigen::VectorXf mean, scale;
    static Normaliser fit(const Eigen::MatrixXf& features, const std::vector<uint8_t>& useFrame);
    Eigen::MatrixXf apply(const Eigen::MatrixXf& features) const;
};

}  // namespace headmotion
