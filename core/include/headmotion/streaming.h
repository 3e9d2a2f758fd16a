// Speech in, head motion out, block by block: the offline path (loadSpeech -> features ->
// ContextRegressor::predict -> PostFilter::apply) run incrementally on a live talker's samples.
//
//   MotionStream live(models, 48000, {.systems = {"mfcc", "cccae"}});
//   for (each captured block)  for (const StreamFrame& f : live.push(block, n))  show(f);
//   for (const StreamFrame& f : live.flush()) show(f);          // the tail, at end of input
//
// Contract: pushing the samples of a take in blocks of ANY sizes and then calling flush() gives,
// frame for frame and bit for bit, what the offline functions give on the whole take:
//   AnalysisResampler   resample(mono, kAnalysisRate)      (libsamplerate, SRC_SINC_BEST_QUALITY)
//   FeatureStream       waveformFrames, mfcc39, fbank27 of the analysis signal, and the jaw's
//                       energy (frameEnergyDb)
//   MotionStream        systemFeatures / predictMotion for each system, with the post-filter
//                       when the system id says so ("cccae_pf", systems.h)
// There is no warm-up: the first frames equal offline ones too (the offline edge handling, a
// repeat of the first frame into the past, is what a stream can do from its start). f0e6 is not
// streamable (its Viterbi path and silence threshold use the whole take) and no saved system
// uses it; it has no stream.
//
// Delays. A stage emits a frame once every input sample it depends on has arrived; the
// look-ahead of each stage (StreamDelays) says how far into the future that is:
//   resampler      analysis sample j (time j/4000 s) depends on input up to j/4000 s +
//                  lookaheadSeconds (the sinc filter's half length, 142.9 samples = 35.7 ms);
//                  libsamplerate emits a sample once that input is in (within a sample or two)
//   framing        frame t (time t/100 s) covers analysis samples [40t-50, 40t+50): 50 samples
//   deltas         mfcc39's delta and delta-delta use frame t+1: 1 frame
//   embedders      the bottleneck of frame t waits for frame t+3 (kHeldFrames: exactness)
//   energy (jaw)   samples [40t-80, 40t+80): 80 samples
//   regression     ±context frames; the future half is `lookahead` frames (25 = the paper;
//                  the output waits for at least kHeldFrames)
//   post-filter    windows of `window` frames every hop: frame t depends on t+window-1 (49);
//                  with a hop > 1 it waits for t+window (the last window, ending at the end of
//                  input, is off the grid and may still cover it)
// frameDependsOnInputBefore() adds them up: no input sample at or after it changes frame t.
// frameNeedsInputUntil() adds the waits on top (kHeldFrames, mfcc39's next frame before a
// frame leaves the feature stage): the input count after which frame t is emitted.
//
// Lower latency (NOT the paper's model): StreamOptions::lookahead < context feeds the
// regression only `lookahead` future frames and fills the rest of its window with the last
// available one, as if the input ended there. The model was trained with 25 future frames, so
// this changes its output (bench/RESULTS.md: local CCA per look-ahead). Default: the
// regressor's own context (the paper's model, exact). predictWithLookahead is the same thing
// offline, for measuring it.
//
// Input is mono (mix a device's channels first, as mixToMono does). The jaw: StreamFrame::energyDb
// is the value the offline jaw maps against the take's 98th percentile (app/render compose.h:
// jawFromAudio = jawLoudDb + jawFromEnergy); a live caller, without the take, takes the loud
// level of the frames so far.
//
// Bad input: InputError for a rate outside kMinStreamRate..kMaxStreamRate, and for NaN or Inf
// samples (naming the sample index); the stream is unchanged by a refused block.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/audio.h"
#include "headmotion/features.h"
#include "headmotion/models.h"

namespace headmotion {

// Device rates a stream accepts: 1 kHz (below any microphone's) to 384 kHz (every audio
// interface's highest).
constexpr int kMinStreamRate = 1000, kMaxStreamRate = 384000;
// The paper's future context: the regression's own ±context (25 frames).
constexpr int kPaperLookahead = -1;
// A net's input frame waits until this many later frames have arrived (or the input ends): a
// float matrix product sums a batch's last (width % 4) columns differently, so the last
// n % 4 frames of a take are known only at its end (streaming.cpp says more). It adds to the
// look-ahead only where that is shorter: the embedders (ae, cccae) and a regression look-ahead < 3.
constexpr int kHeldFrames = 3;

// ---- stage 1: device rate -> the 4 kHz analysis signal -------------------------------------------

class AnalysisResampler {
public:
    // InputError for a rate outside kMinStreamRate..kMaxStreamRate.
    explicit AnalysisResampler(int inputRate);
    ~AnalysisResampler();
    AnalysisResampler(AnalysisResampler&&) noexcept;
    AnalysisResampler& operator=(AnalysisResampler&&) noexcept;

    // Mono samples in [-1, 1] at inputRate; appends the analysis samples now final to `out`.
    void push(const float* samples, std::size_t count, std::vector<float>& out);
    // End of input: appends the rest, so that the whole output has exactly the length and
    // values of resample(): llround(inputSamples * 4000 / inputRate) samples.
    void flush(std::vector<float>& out);

    int inputRate() const { return rate_; }
    long inputSamples() const { return in_; }
    long outputSamples() const { return out_; }
    // How far past analysis sample j's time its value depends on the input (the sinc filter's
    // half length in seconds; 0 when inputRate is already 4000).
    double lookaheadSeconds() const;

private:
    struct State;
    std::unique_ptr<State> state_;
    int rate_ = 0;
    long in_ = 0, out_ = 0;
    bool flushed_ = false;
};

// ---- stage 2: the analysis signal -> per-frame features ------------------------------------------

// The jaw's input: 20 log10(rms + 1e-9) of the mono signal over the 40 ms window centred on
// frame time k/fps (samples [c - h, c + h) with c = llround(k / fps * rate), h = max(1, 0.02 rate),
// clipped to the signal), for k in [0, frames). The offline viewer's jaw follows it.
std::vector<double> frameEnergyDb(const Signal& mono, double fps, long frames);

// One frame of every streamable feature set (columns of the offline matrices).
struct FeatureFrame {
    long index = 0;               // frame t: centred on analysis sample 40t, time t/100 s
    Eigen::VectorXf waveform;     // 100: waveformFrames' column t
    Eigen::VectorXf mfcc39;       // 39: mfcc39's column t
    Eigen::VectorXf fbank27;      // 27: fbank27's column t (only with FeatureStream::Sets::fbank)
    double energyDb = 0;          // frameEnergyDb(analysis, 100, ...)[t]
};

class FeatureStream {
public:
    struct Sets {
        bool waveform = true, mfcc = true, fbank = false;
    };
    explicit FeatureStream(Sets sets);
    FeatureStream() : FeatureStream(Sets{}) {}
    // Analysis samples (4 kHz mono); returns the frames now final, in order: frame t leaves once
    // its energy window (80 samples past its centre) and, with mfcc39, the next frame's window
    // (90) are in.
    std::vector<FeatureFrame> push(const float* samples, std::size_t count);
    // End of input: the remaining frames, frameCount(total samples) in all.
    std::vector<FeatureFrame> flush();
    long samples() const { return total_; }
    const Sets& sets() const { return sets_; }
    long framesEmitted() const { return emitted_; }

    // Look-ahead in analysis samples past frame t's centre (40t) for the features (50, or
    // 90 = 50 + one frame for mfcc39's deltas) and for the energy (80).
    static constexpr int kFramingLookahead = kFrameLength / 2;
    static constexpr int kDeltaLookaheadFrames = 1;
    static constexpr int kEnergyLookahead = 80;

private:
    Sets sets_;
    std::vector<float> buf_;       // analysis samples from bufStart_ on
    long bufStart_ = 0, total_ = 0;
    long emitted_ = 0;             // frames emitted
    long staticDone_ = 0;          // frames whose statics are computed
    Eigen::MatrixXf statics_;      // 13 x 2 ring: mfcc statics of frames staticDone_-2, -1
    std::vector<FeatureFrame> pendingDelta_;  // frames waiting for the next frame's statics
    bool flushed_ = false;
    std::vector<FeatureFrame> emit(bool atEnd);
};

// ---- stage 3: features -> motion ------------------------------------------------------------------

struct StreamOptions {
    // Registry ids (systems.h): "mfcc", "ae", "cccae" and the post-filtered "mfcc_pf", ... .
    std::vector<std::string> systems = {"mfcc", "cccae"};
    // Future frames the regression sees; kPaperLookahead = its context (25, the paper's model).
    // A smaller value is NOT the paper's model (see the top of this file).
    int lookahead = kPaperLookahead;
    int threads = 1;
};

// One system's regression (+ post-filter) on a stream of its input features.
class RegressionStream {
public:
    // lookahead: kPaperLookahead or 0..regressor.context; `postfilter` may be null (none).
    RegressionStream(const ContextRegressor& regressor, const PostFilter* postfilter, int lookahead = kPaperLookahead,
                     int threads = 1);
    // The regressor and post-filter must outlive the stream. One raw feature column per frame,
    // in order (d x k, k >= 0), equal to the offline features (an embedder's bottleneck batched
    // as MotionStream does, see kHeldFrames); returns the motion columns now final (3 x m
    // radians, frames framesOut() on, in order).
    Eigen::MatrixXf push(const Eigen::MatrixXf& features);
    Eigen::MatrixXf flush();
    long framesIn() const { return in_; }
    long framesOut() const { return out_; }
    int lookahead() const { return lookahead_; }
    // Frames past t whose input frame t's output waits for: max(lookahead, kHeldFrames), plus
    // the post-filter's window - 1 (window with a hop > 1).
    int delayFrames() const;
    // Frames past t that frame t's output depends on: lookahead, plus window - 1 with the
    // post-filter (delayFrames() without the wait).
    int dependsOnFrames() const;

private:
    const ContextRegressor* reg_;
    const PostFilter* pf_;
    int lookahead_, threads_;
    long in_ = 0, out_ = 0, regOut_ = 0;
    Eigen::MatrixXf x_;          // normalised input columns from xStart_ on
    long xStart_ = 0;
    Eigen::MatrixXf raw_;        // regression output not yet emitted / needed by the post-filter
    long rawStart_ = 0;
    Eigen::MatrixXf pfSum_;      // post-filter sums and counts from pfStart_ on
    Eigen::VectorXf pfCount_;
    long pfStart_ = 0, nextWindow_ = 0, windowsDone_ = 0;
    bool flushed_ = false;
    Eigen::MatrixXf regress(long upTo, bool atEnd);
    Eigen::MatrixXf postfilter(const Eigen::MatrixXf& motion, bool atEnd);
};

// How long a frame waits for input, stage by stage, for the caller's latency budget: frame t
// (time t/100 s) comes out of push() once the input reaches t/100 s + totalSeconds() (to
// within an analysis sample, 0.25 ms: frameNeedsInputUntil is exact). The waits are the
// look-aheads at the top of this file plus the holds.
struct StreamDelays {
    double resamplerSeconds = 0;  // AnalysisResampler::lookaheadSeconds (0 at 4 kHz)
    // Analysis samples past frame t's centre (40t) before the feature stage lets frame t go:
    // the energy window's 80, or 90 with mfcc39 (the next frame's window, for the deltas).
    int featureSamples = FeatureStream::kEnergyLookahead;
    int lookaheadFrames = 25;     // the regression's future frames (StreamOptions::lookahead)
    int holdFrames = 0;           // waits beyond the look-ahead for exactness (kHeldFrames: the
                                  // embedders, a look-ahead < 3; a post-filter hop > 1)
    int postfilterFrames = 0;     // window - 1 when a system is post-filtered
    double totalSeconds() const;
};

// One output frame: each system's rotation (radians) in StreamOptions::systems order.
struct StreamFrame {
    long index = 0;               // frame t, time t/100 s of the input
    std::vector<Eigen::Vector3f> rotation;
    double energyDb = 0;          // the jaw's input for frame t (frameEnergyDb)
};

class MotionStream {
public:
    // `models` must outlive the stream. UsageError for an unknown system or a model the set
    // lacks (as predictMotion); InputError for a bad rate; std::invalid_argument for a
    // lookahead outside kPaperLookahead..context.
    MotionStream(const ModelSet& models, int inputRate, const StreamOptions& options = {});
    ~MotionStream();
    MotionStream(MotionStream&&) noexcept;
    MotionStream& operator=(MotionStream&&) noexcept;
    // Device-rate mono samples, any block size; the frames every system has now finished.
    std::vector<StreamFrame> push(const float* samples, std::size_t count);
    // End of input: the remaining frames (frameCount of the analysis signal in all).
    std::vector<StreamFrame> flush();
    StreamDelays delays() const;
    // Frame t (every system's rotation and the energy) depends on no input sample at or after
    // this device-rate index. An upper bound by less than a frame: the sinc filter's outermost
    // taps can be too small to change a sample.
    long frameDependsOnInputBefore(long t) const;
    // The device-rate sample count after which push() returns frame t: the dependency above
    // plus the waits (kHeldFrames, the feature stage's). libsamplerate asks for a sample or two
    // more than its filter reaches before it emits.
    long frameNeedsInputUntil(long t) const;
    const StreamOptions& options() const { return options_; }
    // The analysis samples so far (for recording the take).
    long analysisSamples() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    StreamOptions options_;
    long inputCountFor(long analysisCount) const;
    int featureWaitSamples() const;
};

// Offline equivalent of a RegressionStream with `lookahead` (no post-filter): frame t's window
// sees frames up to min(t + lookahead, n - 1), later ones replaced by that frame. lookahead =
// context is exactly ContextRegressor::predict. NOT the paper's model for lookahead < context.
Eigen::MatrixXf predictWithLookahead(const ContextRegressor& regressor, const Eigen::MatrixXf& features, int lookahead,
                                     int threads = 1);

}  // namespace headmotion
