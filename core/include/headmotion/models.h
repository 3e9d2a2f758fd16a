// The paper's three modules (Figure 1) as trainable, saveable values:
//   (A) WaveformEmbedder  the CCCAE on 100-sample waveform frames, 30-d bottleneck; alpha = 0 is
//                         the plain AE. Objective per batch of m frames (our scaling, config.h):
//                         mean((X − p(f(X)))²) − alpha · deepCca(f(X), Y)
//                         with Y the head motion of the same frames (cca.h: sum of the top k
//                         canonical correlations of the batch, ridge r1 = r2 = cca_reg).
//   (B) ContextRegressor  a feed-forward net on ±context frames (51 × d inputs) of any feature
//                         → 3 rotation-vector components, per frame. Inputs normalised with
//                         statistics of the training speaking frames, targets too (outputs are
//                         mapped back to radians).
//   (C) PostFilter        a denoising autoencoder over windows of 50 frames × 3 axes of head
//                         motion, trained on clean motion with per-frame jitter as the
//                         corruption (config.h says why), applied with overlapping windows
//                         (every applyHop frames) whose outputs are averaged per frame.
//
//   ModelSet m = loadModels("out/models");                       // as `experiment` saved them
//   Eigen::Matrix3Xd rot = predictMotion(m, "cccae", audio.analysis, /*postfilter*/ true);
//
// Training data are Sequences: one contiguous piece of a take (a split of it) each, frames as
// columns, with the speaking mask. Training uses only the masked (speaking) frames, but the
// context window of a frame may reach its unmasked neighbours (the audio around a frame is there
// at prediction time too); it never crosses the ends of a sequence (edge frames are repeated).
//
// Training reports each epoch through TrainHooks::onEpoch (loss, validation loss, "cca"),
// stops between batches when *cancel becomes true (returns with result.cancelled), and throws
// nn::TrainingError naming the model, epoch and batch on a non-finite loss.
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/features.h"
#include "headmotion/metrics.h"
#include "headmotion/model_file.h"
#include "headmotion/nn.h"

namespace headmotion {

struct TrainHooks {
    int threads = 0;                                       // ≤ 0: all cores
    const std::atomic<bool>* cancel = nullptr;
    std::function<void(const nn::EpochReport&)> onEpoch;  // progress
};

// Views of one contiguous piece of a take (the pointers must outlive the training call).
struct SequenceView {
    const Eigen::MatrixXf* features = nullptr;  // d × n (raw, un-normalised)
    const Eigen::MatrixXf* motion = nullptr;    // 3 × n radians (rotation vectors); may be null
    const FrameMask* mask = nullptr;            // n entries, 1 = use (speaking)
};

// ---- (A) waveform embedding --------------------------------------------------------------------

struct WaveformEmbedder {
    std::string name;       // "ae" or "cccae"
    double alpha = 0;
    double muLaw = 0;       // companding of the samples before `input` (0 = none; features.h)
    Normaliser input;       // normaliser of the companded frames (training speaking frames)
    nn::Autoencoder net;    // encoder 100 → … → bottleneck, decoder back
    Normaliser motion;      // the motion normaliser used for the CCA term (recorded only)
    // With a CCA context (cccae.cca_context K > 0, cca_context.h): each bottleneck unit's
    // learned temporal filter over ±K frames, the view the CCA term was trained on; no layers =
    // none. Kept with the model; W stays the frame's own code (embed), which the regression sees
    // over its ±25 frames.
    nn::Mlp ccaFilter;

    // Raw waveform frames (100 × n) → the network's input: companded, then normalised.
    Eigen::MatrixXf normalise(const Eigen::MatrixXf& waveform) const;
    // Raw waveform frames (100 × n) → bottleneck features W (bottleneck × n).
    Eigen::MatrixXf embed(const Eigen::MatrixXf& waveform, int threads = 1) const;
};

struct EmbedderTraining {
    std::vector<nn::TrainResult> pretraining;  // one per layer (empty when not pre-trained)
    nn::TrainResult fineTuning;
    double validReconstruction = 0;  // MSE on the validation speaking frames (normalised units)
    double validCca = 0;             // deepCca of the validation bottleneck with the motion
};

// A fresh embedder with the config's sizes (seeded).
WaveformEmbedder makeEmbedder(const CccaeConfig& config, const std::string& name, double alpha, uint64_t seed);
// Fits the normalisers on `train`'s masked frames, pre-trains layer-wise (config.train.
// pretrainEpochs per layer; skipped when `pretrained` is given: its weights are copied), then
// fine-tunes on the CCCAE objective with early stopping on the validation objective. With alpha
// > 0 and config.ccaContext K > 0 the CCA term sees the filtered bottleneck (cca_context.h) and
// batches are spans of consecutive frames (config.h); K must be resolved (not kCcaContextAuto).
EmbedderTraining trainEmbedder(WaveformEmbedder& model, const std::vector<SequenceView>& train,
                               const std::vector<SequenceView>& valid, const CccaeConfig& config,
                               uint64_t seed, const TrainHooks& hooks, const WaveformEmbedder* pretrained = nullptr);
// Greedy layer-wise pre-training only (the part AE and CCCAE share).
std::vector<nn::TrainResult> pretrainEmbedder(WaveformEmbedder& model, const std::vector<SequenceView>& train,
                                              const std::vector<SequenceView>& valid, const CccaeConfig& config,
                                              uint64_t seed, const TrainHooks& hooks);

// ---- (B) context regression ----------------------------------------------------------------------

struct ContextRegressor {
    std::string feature;   // "mfcc", "ae", "cccae", ... (what the inputs are)
    int context = 25;      // ±frames
    Normaliser input;      // d-dim feature normaliser
    Normaliser target;     // 3-dim motion normaliser
    nn::Mlp net;           // (2·context+1)·d → … → 3

    // Raw features (d × n) → motion (3 × n, radians) for every frame.
    Eigen::MatrixXf predict(const Eigen::MatrixXf& features, int threads = 1) const;
};

// Columns t−context … t+context of `normalised` (edge frames repeated), stacked frame-major,
// for each t in `frames`: ((2·context+1)·d) × frames.size().
Eigen::MatrixXf contextWindows(const Eigen::MatrixXf& normalised, const std::vector<Eigen::Index>& frames, int context);

ContextRegressor makeRegressor(const RegressionConfig& config, const std::string& feature, int featureDim, uint64_t seed);
struct RegressorTraining {
    std::vector<nn::TrainResult> pretraining;
    nn::TrainResult fineTuning;
};
// Fits the normalisers on train's masked frames, pre-trains the hidden layers layer-wise as
// autoencoders on up to config.pretrainFrames random training inputs, then trains on MSE.
// Early stopping watches config.stopOn on `valid`; "local_cca" uses `metric`'s window, hop,
// components and ridge over the valid sequences side by side (falling back to the MSE when the
// split is shorter than one window).
RegressorTraining trainRegressor(ContextRegressor& model, const std::vector<SequenceView>& train,
                                 const std::vector<SequenceView>& valid, const RegressionConfig& config,
                                 uint64_t seed, const TrainHooks& hooks, const std::string& modelName,
                                 const MetricOptions& metric = {});

// ---- (C) post-filter -----------------------------------------------------------------------------

struct PostFilter {
    int window = 50;
    int hop = 1;           // applied every `hop` frames
    Normaliser motion;     // 3-dim
    nn::Autoencoder net;   // (3·window) → … → (3·window)

    // Filters a whole track (3 × n, radians); a track shorter than the window is padded by
    // repeating its last frame and cut back.
    Eigen::MatrixXf apply(const Eigen::MatrixXf& motion, int threads = 1) const;
};

PostFilter makePostFilter(const PostFilterConfig& config, uint64_t seed);
// Trains on the clean motion of `train` (all frames of each sequence: smoothness does not depend
// on speaking), windows every config.trainHop frames; validation on `valid`.
std::vector<nn::TrainResult> trainPostFilter(PostFilter& model, const std::vector<SequenceView>& train,
                                             const std::vector<SequenceView>& valid, const PostFilterConfig& config,
                                             uint64_t seed, const TrainHooks& hooks);

// ---- the saved set ---------------------------------------------------------------------------------

// What `experiment` saves in DIR/models/ (one .hmm per model, plus .npz copies for Python):
//   ae.hmm, cccae.hmm                      WaveformEmbedder
//   regression_mfcc.hmm, regression_ae.hmm, regression_cccae.hmm   ContextRegressor
//   postfilter.hmm                         PostFilter
//   pretrained.hmm                         WaveformEmbedder: the layer-wise pre-trained autoencoder
//                                          every CCCAE starts from (alpha_sweep.h; absent in older folders)
//   config.json                            the experiment's config
struct ModelSet {
    std::map<std::string, WaveformEmbedder> embedders;    // "ae", "cccae"
    std::map<std::string, ContextRegressor> regressors;   // by system: "mfcc", "ae", "cccae"
    PostFilter postfilter;
    bool hasPostfilter = false;
    WaveformEmbedder pretrained;
    bool hasPretrained = false;
    std::string configJson;
};

ModelFile toModelFile(const WaveformEmbedder& m);
ModelFile toModelFile(const ContextRegressor& m);
ModelFile toModelFile(const PostFilter& m);
// InputError "<file>:entry <name>: ..." for a missing or inconsistent entry.
WaveformEmbedder embedderFromFile(const ModelFile& f, const std::string& file);
ContextRegressor regressorFromFile(const ModelFile& f, const std::string& file);
PostFilter postFilterFromFile(const ModelFile& f, const std::string& file);

// Writes every model (and .npz copies) into `dir` (created).
void saveModels(const std::string& dir, const ModelSet& models);
// Loads what is there; InputError naming the file for anything missing, truncated or corrupt.
ModelSet loadModels(const std::string& dir);

// The input features of `system` for a take (mono 4 kHz): mfcc39, or the embedder's bottleneck.
Eigen::MatrixXf systemFeatures(const ModelSet& models, const std::string& system, const Signal& mono4k, int threads = 1);
// Features → regression → (optional) post-filter: 3 × frames radians at 100 Hz.
Eigen::MatrixXf predictMotion(const ModelSet& models, const std::string& system, const Signal& mono4k,
                              bool postfilter, int threads = 1);

}  // namespace headmotion
