// A small neural-network engine on Eigen: dense layers, MLPs, MSE, Adam, a mini-batch training
// loop with early stopping, and autoencoders with greedy layer-wise pre-training.
//
// Layout: frames are COLUMNS everywhere (dims × frames). A layer computes
//     A = f(W·X + b),   W: out × in,  b: out,  f ∈ {linear, tanh, ReLU, sigmoid}.
// Weights are float32 in the product (nn::Mlp); the same code runs in double (nn::MlpD) for
// gradient checks.
//
// Reproducibility: the same seed gives bit-identical weights and outputs at every thread count.
// Work is split into chunks of columns (forward, input gradient), rows (weight gradient) and
// elements (Adam) whose bounds depend on the batch and layer sizes only; each chunk is computed
// by the same sequence of operations whichever thread runs it, and nothing is summed across
// chunks. The thread count changes only how many chunks run at once.
//
// Typical use, a regression net:
//     nn::Mlp net({{1530, 512, 512, 512, 3}, {Tanh, Tanh, Tanh, Linear}}, /*seed*/ 1);
//     nn::TrainOptions opt;  opt.modelName = "M_MFCC";  opt.onEpoch = print;
//     nn::TrainResult r = nn::trainRegression(net, X, Y, &Xvalid, &Yvalid, opt);
//     Eigen::MatrixXf pred = net.predict(Xtest, opt.threads);
//
// A custom objective (e.g. the CCCAE: reconstruction MSE − α·deep-CCA on the bottleneck) is a
// TrainingProblem whose batchStep runs MlpPass::forward/backward on the encoder and the decoder
// and adds the extra gradient at the bottleneck before the encoder's backward:
//     code = encPass.forward(batchX);  recon = decPass.forward(code);
//     loss = nn::mseLoss(recon, batchX, &dRecon);
//     decPass.backward(dRecon, grads[1], &dCode);
//     cca = headmotion::deepCca(code, batchMotion, ccaOpt, &dCca);   // cca.h, float in/out
//     dCode -= alpha * dCca;  encPass.backward(dCode, grads[0]);
//     return loss - alpha * cca;
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace headmotion::nn {

// Training stopped on a non-finite loss (or another numerical failure); the message names the
// model, the epoch and the batch: "M_MFCC: training loss is NaN at epoch 3, batch 17 ...".
class TrainingError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

enum class Activation { Linear, Tanh, Relu, Sigmoid };
const char* activationName(Activation a);                             // "linear", "tanh", "relu", "sigmoid"
std::optional<Activation> parseActivation(const std::string& name);  // inverse; nullopt if unknown

// Layer sizes {in, hidden..., out} and one activation per layer (sizes.size() − 1 of them).
struct MlpSpec {
    std::vector<int> sizes;
    std::vector<Activation> activations;
};

template <typename Scalar>
struct DenseLayer {
    using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    Matrix weight;  // out × in
    Vector bias;    // out
    Activation activation = Activation::Linear;
    int inputSize() const { return int(weight.cols()); }
    int outputSize() const { return int(weight.rows()); }
};

// Gradients of a loss with respect to every layer's weight and bias (same shapes).
template <typename Scalar>
struct MlpGradients {
    std::vector<typename DenseLayer<Scalar>::Matrix> weight;
    std::vector<typename DenseLayer<Scalar>::Vector> bias;
};

template <typename Scalar>
class MlpT {
public:
    using Matrix = typename DenseLayer<Scalar>::Matrix;
    using Vector = typename DenseLayer<Scalar>::Vector;

    MlpT() = default;
    // Random initialisation from Rng(seed, its tag) (seed.h): He-normal
    // (std sqrt(2/in)) for ReLU layers, Xavier-uniform (±sqrt(6/(in+out))) for the others;
    // biases zero. std::invalid_argument if the spec is inconsistent.
    MlpT(const MlpSpec& spec, std::uint64_t seed);

    std::vector<DenseLayer<Scalar>> layers;

    int inputSize() const;
    int outputSize() const;
    MlpSpec spec() const;
    std::size_t parameterCount() const;
    MlpGradients<Scalar> zeroGradients() const;  // correctly shaped, zero
    template <typename Other>
    MlpT<Other> cast() const {
        MlpT<Other> out;
        for (const auto& l : layers)
            out.layers.push_back({l.weight.template cast<Other>(), l.bias.template cast<Other>(), l.activation});
        return out;
    }

    // Inference on any number of frames (inputSize × frames → outputSize × frames), in chunks
    // of at most 1024 frames so memory stays small; `threads` ≤ 0 means omp_get_max_threads().
    Matrix predict(const Matrix& input, int threads = 1) const;
};

using Mlp = MlpT<float>;
using MlpD = MlpT<double>;

// Forward and backward passes on batches of up to `maxBatch` frames, with every buffer
// allocated once here (no allocation per batch). Keeps a pointer to the network and to the
// forward input: both must stay alive and unchanged until backward() returns.
template <typename Scalar>
class MlpPass {
public:
    using Matrix = typename MlpT<Scalar>::Matrix;
    using ConstView = Eigen::Map<const Matrix>;

    MlpPass(const MlpT<Scalar>& net, int maxBatch, int threads = 1);

    // Runs `input` (inputSize × n, n ≤ maxBatch; e.g. another pass's output) through the
    // network and returns the output (outputSize × n), valid until the next forward().
    ConstView forward(ConstView input);
    // The same on columns [firstColumn, firstColumn + count) of `input` (count < 0: to the end).
    ConstView forward(const Matrix& input, Eigen::Index firstColumn = 0, Eigen::Index count = -1);
    ConstView output() const;

    // Given dLoss/dOutput (outputSize × n of the last forward), overwrites `grads` with
    // dLoss/dWeights and, if `inputGradient` is given, sets it to dLoss/dInput (inputSize × n).
    void backward(const Eigen::Ref<const Matrix>& outputGradient, MlpGradients<Scalar>& grads,
                  Matrix* inputGradient = nullptr);

    int maxBatch() const { return maxBatch_; }
    int threads() const { return threads_; }

private:
    const MlpT<Scalar>* net_;
    int maxBatch_;
    int threads_;
    Eigen::Index batch_ = 0;
    const Scalar* input_ = nullptr;
    std::vector<Matrix> activations_;  // per layer, out_l × maxBatch
    Matrix delta_[2];                  // ping-pong dLoss/dZ buffers, maxWidth × maxBatch
};

// Mean squared error over all elements, mean((pred − target)²) as PyTorch's MSELoss; when
// `gradient` is given it receives dLoss/dPred = 2(pred − target)/(rows·cols). Accumulated in
// double.
template <typename Scalar>
double mseLoss(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& prediction,
               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& target,
               Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* gradient = nullptr);

// Adam as in PyTorch: m = β1·m + (1−β1)·g, v = β2·v + (1−β2)·g²,
// w −= lr/(1−β1^t) · m / (sqrt(v)/sqrt(1−β2^t) + ε). Defaults are the paper's learning rate.
struct AdamOptions {
    double learningRate = 2e-4;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double epsilon = 1e-8;
};

class Adam {
public:
    Adam(const Mlp& net, AdamOptions options = {});
    void step(Mlp& net, const MlpGradients<float>& grads, int threads = 1);
    long steps() const { return steps_; }
    const AdamOptions& options() const { return options_; }

private:
    AdamOptions options_;
    long steps_ = 0;
    MlpGradients<float> m_, v_;
};

// ---- the training loop ------------------------------------------------------------------------

struct EpochReport {
    std::string modelName;
    int epoch = 0;            // 1-based
    int maxEpochs = 0;
    double trainLoss = 0;     // mean of the batch losses of this epoch
    double validLoss = 0;     // NaN when there is no validation set
    bool improved = false;    // best validation loss so far (weights kept)
    double seconds = 0;       // this epoch's wall time
    std::vector<std::pair<std::string, double>> metrics;  // extra numbers (e.g. "cca")
};

struct TrainOptions {
    std::string modelName = "model";  // names the model in progress reports and errors
    int maxEpochs = 100;
    int batchSize = 512;
    int patience = 10;                // stop after this many epochs without improvement; 0 = never
    std::uint64_t seed = 1;           // shuffling (and noise, where used)
    int threads = 0;                  // ≤ 0: omp_get_max_threads()
    AdamOptions adam;
    const std::atomic<bool>* cancel = nullptr;         // checked between batches
    std::function<void(const EpochReport&)> onEpoch;  // after each epoch (progress, plots)
};

struct TrainResult {
    int epochs = 0;                  // epochs run
    int bestEpoch = 0;               // whose weights the nets hold now (last epoch if no validation)
    double bestValidLoss = 0;        // NaN without validation
    double finalTrainLoss = 0;
    bool stoppedEarly = false;
    bool cancelled = false;          // the cancel flag was seen; nets hold the best weights so far
    std::vector<EpochReport> history;
};

// What to optimise and how one batch's loss and gradients are computed. The loop shuffles the
// training frames each epoch (seeded), cuts them into batches, calls batchStep, applies Adam to
// every net, evaluates the validation loss after each epoch, keeps the best weights and stops
// after `patience` epochs without improvement. A non-finite loss throws TrainingError.
struct TrainingProblem {
    std::vector<Mlp*> nets;
    Eigen::Index trainFrames = 0;
    // Loss on the training frames `batch` (column indices); must overwrite grads[i] for nets[i].
    std::function<double(const std::vector<Eigen::Index>& batch, std::vector<MlpGradients<float>>& grads)> batchStep;
    // Loss on the validation data with the current weights; empty: no validation, no early stop.
    std::function<double()> validationLoss;
    // Optional: adds extra metrics to each epoch's report (called after validation).
    std::function<void(EpochReport&)> addMetrics;
};

TrainResult train(TrainingProblem& problem, const TrainOptions& options);

// Copies the columns `batch` of `source` into the first batch.size() columns of `dest`
// (which must have source.rows() rows and at least batch.size() columns).
void gatherColumns(const Eigen::MatrixXf& source, const std::vector<Eigen::Index>& batch, Eigen::MatrixXf& dest);

// MSE regression: inputs (in × frames) → targets (out × frames). Validation optional (both or
// neither pointer).
TrainResult trainRegression(Mlp& net, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf& targets,
                            const Eigen::MatrixXf* validInputs, const Eigen::MatrixXf* validTargets,
                            const TrainOptions& options);

// MSE of net(inputs) against targets, in chunks (for validation and reports).
double evaluateMse(const Mlp& net, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf& targets, int threads = 1);

// ---- autoencoders -----------------------------------------------------------------------------

struct Autoencoder {
    Mlp encoder;  // in → … → code
    Mlp decoder;  // code → … → in
    Eigen::MatrixXf encode(const Eigen::MatrixXf& x, int threads = 1) const { return encoder.predict(x, threads); }
    Eigen::MatrixXf reconstruct(const Eigen::MatrixXf& x, int threads = 1) const {
        return decoder.predict(encoder.predict(x, threads), threads);
    }
};

// encoderSizes {100, 512, 256, 30}: the encoder uses `hidden` on its hidden layers and `code`
// on the bottleneck; the decoder mirrors the sizes {30, 256, 512, 100} with `hidden` and
// `output` on the last layer. Encoder and decoder draw from seeds derived from `seed`.
Autoencoder makeAutoencoder(const std::vector<int>& encoderSizes, Activation hidden, Activation code,
                            Activation output, std::uint64_t seed);

// Trains encoder+decoder to reconstruct `inputs` (MSE). inputNoise > 0 makes it a denoising
// autoencoder: Gaussian noise of that standard deviation (seeded) is added to each batch's
// input, the target stays clean. Validation (clean → clean) optional.
TrainResult trainAutoencoder(Autoencoder& ae, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf* validInputs,
                             const TrainOptions& options, double inputNoise = 0.0);

// Greedy layer-wise pre-training: for each depth i, trains encoder layer i with its mirror
// decoder layer as a shallow autoencoder on the codes of the layers below (model names
// "<modelName>/layer<i>"), then the caller fine-tunes with trainAutoencoder. Returns one result
// per depth.
std::vector<TrainResult> pretrainAutoencoder(Autoencoder& ae, const Eigen::MatrixXf& inputs,
                                             const Eigen::MatrixXf* validInputs, const TrainOptions& options,
                                             double inputNoise = 0.0);

// The number of threads to use for `threads` ≤ 0 (omp_get_max_threads()), else `threads`.
int resolveThreads(int threads);

}  // namespace headmotion::nn
