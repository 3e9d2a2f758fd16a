// Every parameter of the experiment in one struct, with the paper's values where the paper gives
// them and ours (marked "our choice") where it does not; read from JSON and written back in full.
//
//   ExperimentConfig c = loadConfig("my.json");     // keys not given keep the defaults
//   c = quickConfig(c);                              // --quick: few epochs, for smoke tests
//   std::string text = configJson(c);                // every key, pretty-printed
//
// JSON layout (assets/default-config.json is exactly configJson(ExperimentConfig{})):
//   { "format_version": 1, "framing": {...}, "vad": {...}, "motion": {...}, "cccae": {..., "train": {...}},
//     "regression": {..., "train": {...}}, "postfilter": {..., "train": {...}},
//     "metrics": {...}, "seed": 1, "threads": 0, "quick": false, "quick_epochs": 2 }
// An unknown key is an InputError "<file>:key cccae.bottlenek: unknown key (known: ...)"; a
// value of the wrong type or out of range is "<file>:key cccae.alpha: expected a number >= 0".
//
// WHY THESE LAYER SIZES AND ACTIVATIONS (the paper gives only the 100-d input, the 30-d
// bottleneck, the ±25-frame context and the 50-frame post-filter window):
//   CCCAE 100-512-256-30-256-512-100, tanh hidden, LINEAR bottleneck and output.
//     - 512 then 256 widens first: one 25 ms frame of 4 kHz speech needs a rich basis (a frame
//       holds ~1-5 pitch periods at any phase) before it can be squeezed to 30 numbers; two
//       hidden layers each side are the shallowest net that can compute energy-like
//       (quadratic) and spectral-shape features of the frame, which is what relates to motion.
//     - tanh: smooth, zero-centred, bounded, the usual choice for autoencoders trained with
//       layer-wise pre-training (ReLU units die under greedy shallow pre-training).
//     - linear bottleneck: the deep-CCA term is invariant to affine maps but not to a
//       saturating one; a linear code keeps the whitening in the CCA well conditioned and lets
//       the regression see unsquashed values. Linear output: the normalised waveform is
//       unbounded (unit variance), so a tanh output would clip the peaks.
//   Regression (51 × d)-512-512-512-3, tanh hidden, linear output (1530 inputs for the 30-d
//     W features, 1989 for MFCC-39). Three hidden layers of 512: the same net for every feature
//     (the paper's point is the input, not the regressor), deep enough for pre-training to
//     matter and still ~1.5 M MACs a frame, so the 30-minute benchmark trains in minutes on two
//     cores. Linear output because the targets are normalised rotations, not bounded.
//   Post-filter 150-256-64-256-150, tanh hidden, linear output: 50 frames × 3 axes in; a
//     64-d code is far fewer numbers than the 150 inputs but more than the few degrees of
//     freedom of 500 ms of smooth head motion (a few low-frequency components per axis), so it
//     passes smooth motion and cannot reproduce frame-to-frame jitter.
//   Corruption for the post-filter (our choice; paper: trained on clean motion, it learns "how
//     the smooth head motion over a period should be"): "jitter" adds white Gaussian noise of
//     `jitter` standard deviations (in the normalised motion units) to each frame of the clean
//     window, independently per frame and axis, and the target is the clean window. White
//     per-frame noise is exactly the defect of a frame-wise regression's output (each frame is
//     predicted on its own, so errors are uncorrelated from frame to frame), while the motion's
//     own sudden movements stay in the clean targets, so the filter learns to keep them. The
//     paper's objection to Gaussian noise is that the *output* would lose quick movements;
//     here the targets keep them. "none" trains a plain autoencoder on clean windows.
//   CCA batches of 1024 frames (> 30 × 30 bottleneck by far; DESIGN.md asks for ≥ 500) drawn
//     at random from the training speaking frames ("random"), so each batch estimates the
//     correlation over the whole training set, as the paper's CCA(f(X), Y) over the sequence;
//     "consecutive" uses blocks of consecutive speaking frames instead. With a CCA context
//     (cca_context K > 0) a CCCAE batch is instead spans of 128 consecutive frames at random
//     places (about 8 per batch, as many as hold `batch` speaking frames), each encoded with K
//     frames of margin either side: h(t) needs the code of t's neighbours, and 128-frame spans
//     keep the margins' extra encoding to 2K/128 while a batch still samples 8 places.
//   The reconstruction term is the MEAN squared error per element (PyTorch's MSELoss), not the
//     paper's sum over frames: with normalised inputs it starts near 1, the same scale as the
//     CCA term (a sum of 3 correlations ≤ 3), so α = 1 means a real balance rather than a
//     CCA term drowned by a sum over 1024 × 100 elements.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/metrics.h"
#include "headmotion/nn.h"
#include "headmotion/vad.h"

namespace headmotion {

inline constexpr int kCcaContextAuto = -1;
inline constexpr int kMaxCcaContextFrames = 100;  // ±1 s, the lag analysis's default range

struct TrainingConfig {
    int epochs = 30;            // at most
    int batch = 512;            // frames per mini-batch
    int patience = 5;           // epochs without validation improvement before stopping
    int pretrainEpochs = 3;     // per layer, greedy layer-wise pre-training (0 = none)
    double learningRate = 2e-4; // Adam (paper)
};

struct CccaeConfig {
    std::vector<int> encoderHidden{512, 256};  // decoder mirrors them
    int bottleneck = 30;                       // paper: 30 (15/30/60 tried)
    nn::Activation hiddenActivation = nn::Activation::Tanh;
    nn::Activation codeActivation = nn::Activation::Linear;
    nn::Activation outputActivation = nn::Activation::Linear;
    double alpha = 1.0;                        // paper: 1 for the CCCAE; the AE is alpha 0
    int ccaComponents = 3;                     // k: motion has 3 dims
    double ccaReg = 1e-4;                      // r1 = r2 (absolute ridge on the covariances)
    std::string ccaBatching = "random";        // "random" | "consecutive"
    // ±frames of bottleneck the CCA term relates to each motion frame (cca_context.h); 0 = the
    // paper's same-frame term; kCcaContextAuto = chosen from the training split's lag analysis
    // (config.json then records the number chosen). Only the CCCAE (alpha > 0) uses it.
    int ccaContext = 0;
    double muLaw = 255;                        // input companding (0 = linear samples; README)
    TrainingConfig train{40, 1024, 5, 3, 1e-3};  // batch = the CCA batch (≥ 500 frames); lr: README
};

struct RegressionConfig {
    int context = 25;                          // ±25 frames = 51 frames (paper)
    std::vector<int> hidden{512, 512, 512};
    nn::Activation hiddenActivation = nn::Activation::Tanh;
    nn::Activation outputActivation = nn::Activation::Linear;
    int pretrainFrames = 16384;                // frames materialised for pre-training (memory cap)
    double inputDropout = 0.2;                 // fraction of input values zeroed per training batch (README)
    // What early stopping watches on the validation split (README): "local_cca" (1 − the mean
    // local CCA of prediction and ground truth, with the experiment's metric options) or "mse".
    std::string stopOn = "local_cca";
    TrainingConfig train{20, 512, 4, 2, 2e-4};
};

struct PostFilterConfig {
    int window = 50;                           // frames (500 ms, paper)
    std::vector<int> hidden{256, 64};          // encoder; decoder mirrors
    nn::Activation hiddenActivation = nn::Activation::Tanh;
    nn::Activation codeActivation = nn::Activation::Tanh;
    nn::Activation outputActivation = nn::Activation::Linear;
    std::string corruption = "jitter";         // "jitter" | "none"
    double jitter = 0.5;                       // noise SD in normalised motion units
    int trainHop = 2;                          // frames between training windows
    int applyHop = 1;                          // frames between windows when filtering
    TrainingConfig train{30, 512, 5, 2, 2e-4};
};

struct MotionConfig {
    std::string joint;                         // empty: the head found by name (bvh.h findHeadJoint)
    std::string relativeTo;                    // empty: global orientation
};

struct ExperimentConfig {
    // Framing is fixed by features.h (4 kHz, 100-sample windows, 40-sample shift); recorded so
    // config.json says everything. Loading a config with other values is an error.
    int analysisRate = 4000;
    int frameLength = 100;
    int frameShift = 40;
    VadConfig vad;
    MotionConfig motion;
    CccaeConfig cccae;
    RegressionConfig regression;
    PostFilterConfig postfilter;
    MetricOptions metrics;                     // window 300, hop 300, 1 component, ...
    uint64_t seed = 1;
    int threads = 0;                           // 0 = all cores (omp_get_max_threads)
    bool quick = false;
    int quickEpochs = 2;
};

// The layout of config.json, written as its first key "format_version"; a newer version than
// kConfigFormatVersion is an InputError naming the file. Version 1 had no metrics.local_cca: a
// file that says version 1 was scored with the per-window fit and reads so. A file without a
// version (a user's partial config) takes the defaults for what it leaves out.
inline constexpr unsigned kConfigFormatVersion = 2;

// The defaults, with `overrides` (a JSON file) applied; InputError naming the key and file.
ExperimentConfig loadConfig(const std::string& path);
ExperimentConfig parseConfig(const std::string& json, const std::string& name, const ExperimentConfig& base = {});
// The VAD of a saved config (a models folder's, ModelSet::configJson): the default VAD when the
// text is empty or from another version, so speaking frames can always be marked.
VadConfig vadOfConfig(const std::string& json, const std::string& name);
// Every key, pretty-printed JSON (2-space indent, trailing newline).
std::string configJson(const ExperimentConfig& config);
// --quick: every epochs ≤ quickEpochs, pre-training ≤ 1 epoch, patience ≤ 2, bootstrap ≤ 200.
ExperimentConfig quickConfig(const ExperimentConfig& config);
// InputError "<name>:key K: ..." for values out of range (also called by parseConfig).
void validateConfig(const ExperimentConfig& config, const std::string& name);

}  // namespace headmotion
