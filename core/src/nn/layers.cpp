// Dense layers, MLPs, forward/backward passes, MSE and Adam.
//
// Threading: one OpenMP team per pass, working on chunks whose bounds depend on the batch and
// layer sizes only, never on the thread count. The forward pass and the input gradient run on
// column chunks (each chunk through every layer, no synchronisation); weight gradients on row
// chunks of dW (one barrier per layer); Adam on element chunks of each array. Each chunk is one
// serial Eigen expression (Eigen's own threading is off: EIGEN_DONT_PARALLELIZE), computed the
// same way whichever thread runs it, so the numbers are bit-identical at every thread count.
#include "headmotion/nn.h"
#include "headmotion/seed.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace headmotion::nn {

const char* activationName(Activation a) {
    switch (a) {
    case Activation::Linear: return "linear";
    case Activation::Tanh: return "tanh";
    case Activation::Relu: return "relu";
    case Activation::Sigmoid: return "sigmoid";
    }
    return "linear";
}

std::optional<Activation> parseActivation(const std::string& name) {
    for (Activation a : {Activation::Linear, Activation::Tanh, Activation::Relu, Activation::Sigmoid})
        if (name == activationName(a)) return a;
    return std::nullopt;
}

int resolveThreads(int threads) { return threads > 0 ? threads : std::max(1, omp_get_max_threads()); }

namespace {

constexpr std::uint64_t kWeightsTag = 0x3E1647;  // the initial weights' stream (seed.h)

struct Range {
    Eigen::Index begin, size;
};

// Work units of a pass: about kChunksPerPass of them (enough to keep 4 threads busy), at least
// `minChunk` long so each product stays large enough to run at full speed, and a multiple of 16
// floats so chunks start on the same alignment (and never share a cache line of dW).
constexpr Eigen::Index kChunksPerPass = 4, kMinColumnChunk = 64, kMinRowChunk = 32;

struct Chunks {
    Eigen::Index size, length, count;  // `size` items cut into `count` chunks of `length` (the last shorter)
    Chunks(Eigen::Index n, Eigen::Index minChunk)
        : size(n), length((std::max(minChunk, (n + kChunksPerPass - 1) / kChunksPerPass) + 15) / 16 * 16),
          count((n + length - 1) / length) {}
    Range chunk(Eigen::Index c) const { return {c * length, std::min(length, size - c * length)}; }
    // Chunks [first, last) go to thread t of nt: contiguous, in order.
    Eigen::Index first(int t, int nt) const { return count * t / nt; }
    Eigen::Index last(int t, int nt) const { return count * (t + 1) / nt; }
};

// Threads worth using for a batch: one when the GEMM work is too small to pay for waking a
// team (about 10 µs per region, far more when the machine is busy). Changes only the speed.
template <typename Scalar>
int teamSize(const MlpT<Scalar>& net, Eigen::Index n, int threads) {
    double macs = 0;
    for (const auto& l : net.layers) macs += double(l.weight.size()) * double(n);
    if (macs < 1e6) return 1;
    return int(std::min<Eigen::Index>(threads, Chunks(n, kMinColumnChunk).count));
}

template <typename Block, typename Vec>
void biasAndActivate(Block out, const Vec& bias, Activation a) {
    switch (a) {
    case Activation::Linear: out.colwise() += bias; break;
    case Activation::Tanh: out = (out.colwise() + bias).array().tanh().matrix(); break;
    case Activation::Relu: out = (out.colwise() + bias).cwiseMax(typename Block::Scalar(0)); break;
    case Activation::Sigmoid: out = (out.colwise() + bias).array().logistic().matrix(); break;
    }
}

// delta ⊙= f'(z), written in terms of the layer output a = f(z).
template <typename DBlock, typename ABlock>
void multiplyDerivative(DBlock delta, const ABlock& a, Activation act) {
    using S = typename DBlock::Scalar;
    switch (act) {
    case Activation::Linear: break;
    case Activation::Tanh: delta.array() *= S(1) - a.array().square(); break;
    case Activation::Relu: delta = (a.array() > S(0)).select(delta, S(0)); break;
    case Activation::Sigmoid: delta.array() *= a.array() * (S(1) - a.array()); break;
    }
}

}  // namespace

// ---- MlpT ---------------------------------------------------------------------------------------

template <typename Scalar>
MlpT<Scalar>::MlpT(const MlpSpec& spec, std::uint64_t seed) {
    if (spec.sizes.size() < 2) throw std::invalid_argument("MlpSpec needs at least an input and an output size");
    if (spec.activations.size() != spec.sizes.size() - 1)
        throw std::invalid_argument("MlpSpec needs one activation per layer (" + std::to_string(spec.sizes.size() - 1) +
                                    "), got " + std::to_string(spec.activations.size()));
    for (int s : spec.sizes)
        if (s <= 0) throw std::invalid_argument("MlpSpec sizes must be positive");
    Rng rng(seed, kWeightsTag);
    for (std::size_t l = 0; l + 1 < spec.sizes.size(); ++l) {
        int in = spec.sizes[l], out = spec.sizes[l + 1];
        DenseLayer<Scalar> layer;
        layer.activation = spec.activations[l];
        layer.weight.resize(out, in);
        layer.bias = Vector::Zero(out);
        Scalar* w = layer.weight.data();
        if (layer.activation == Activation::Relu) {
            double sd = std::sqrt(2.0 / in);
            for (Eigen::Index i = 0; i < layer.weight.size(); ++i) w[i] = Scalar(sd * rng.normal());
        } else {
            double a = std::sqrt(6.0 / (in + out));
            for (Eigen::Index i = 0; i < layer.weight.size(); ++i) w[i] = Scalar(a * (2.0 * rng.uniform() - 1.0));
        }
        layers.push_back(std::move(layer));
    }
}

template <typename Scalar>
int MlpT<Scalar>::inputSize() const {
    return layers.empty() ? 0 : layers.front().inputSize();
}

template <typename Scalar>
int MlpT<Scalar>::outputSize() const {
    return layers.empty() ? 0 : layers.back().outputSize();
}

template <typename Scalar>
MlpSpec MlpT<Scalar>::spec() const {
    MlpSpec s;
    if (layers.empty()) return s;
    s.sizes.push_back(inputSize());
    for (const auto& l : layers) {
        s.sizes.push_back(l.outputSize());
        s.activations.push_back(l.activation);
    }
    return s;
}

template <typename Scalar>
std::size_t MlpT<Scalar>::parameterCount() const {
    std::size_t n = 0;
    for (const auto& l : layers) n += std::size_t(l.weight.size() + l.bias.size());
    return n;
}

template <typename Scalar>
MlpGradients<Scalar> MlpT<Scalar>::zeroGradients() const {
    MlpGradients<Scalar> g;
    for (const auto& l : layers) {
        g.weight.push_back(Matrix::Zero(l.weight.rows(), l.weight.cols()));
        g.bias.push_back(Vector::Zero(l.bias.size()));
    }
    return g;
}

template <typename Scalar>
typename MlpT<Scalar>::Matrix MlpT<Scalar>::predict(const Matrix& input, int threads) const {
    if (layers.empty()) return input;
    if (input.rows() != inputSize())
        throw std::invalid_argument("Mlp::predict: input has " + std::to_string(input.rows()) + " rows, the network takes " +
                                    std::to_string(inputSize()));
    const Eigen::Index frames = input.cols();
    Matrix out(outputSize(), frames);
    if (frames == 0) return out;
    const Eigen::Index chunk = std::min<Eigen::Index>(1024, frames);
    MlpPass<Scalar> pass(*this, int(chunk), threads);
    for (Eigen::Index c = 0; c < frames; c += chunk) {
        Eigen::Index n = std::min(chunk, frames - c);
        out.middleCols(c, n) = pass.forward(input, c, n);
    }
    return out;
}

// ---- MlpPass ------------------------------------------------------------------------------------

template <typename Scalar>
MlpPass<Scalar>::MlpPass(const MlpT<Scalar>& net, int maxBatch, int threads)
    : net_(&net), maxBatch_(std::max(1, maxBatch)), threads_(resolveThreads(threads)) {
    if (net.layers.empty()) throw std::invalid_argument("MlpPass: the network has no layers");
    Eigen::Index widest = net.inputSize();
    for (const auto& l : net.layers) {
        activations_.emplace_back(l.outputSize(), maxBatch_);
        widest = std::max<Eigen::Index>(widest, l.outputSize());
    }
    delta_[0].resize(widest, maxBatch_);
    delta_[1].resize(widest, maxBatch_);
}

template <typename Scalar>
typename MlpPass<Scalar>::ConstView MlpPass<Scalar>::forward(const Matrix& input, Eigen::Index firstColumn,
                                                             Eigen::Index count) {
    if (count < 0) count = input.cols() - firstColumn;
    if (firstColumn < 0 || count < 0 || firstColumn + count > input.cols())
        throw std::invalid_argument("MlpPass::forward: columns " + std::to_string(firstColumn) + "+" +
                                    std::to_string(count) + " outside an input of " + std::to_string(input.cols()));
    return forward(ConstView(input.data() + firstColumn * input.rows(), input.rows(), count));
}

template <typename Scalar>
typename MlpPass<Scalar>::ConstView MlpPass<Scalar>::forward(ConstView input) {
    const auto& layers = net_->layers;
    const Eigen::Index count = input.cols();
    if (input.rows() != net_->inputSize())
        throw std::invalid_argument("MlpPass::forward: input has " + std::to_string(input.rows()) +
                                    " rows, the network takes " + std::to_string(net_->inputSize()));
    if (count > maxBatch_)
        throw std::invalid_argument("MlpPass::forward: batch of " + std::to_string(count) + " frames exceeds " +
                                    std::to_string(maxBatch_));
    batch_ = count;
    input_ = input.data();
    const Eigen::Index n = count;
    const int T = teamSize(*net_, n, threads_);
    const Chunks columns(n, kMinColumnChunk);
#pragma omp parallel num_threads(T) if (T > 1)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        for (Eigen::Index c = columns.first(t, nt); c < columns.last(t, nt); ++c) {
            const Range cols = columns.chunk(c);
            for (std::size_t l = 0; l < layers.size(); ++l) {
                const auto& layer = layers[l];
                const Scalar* inData = l == 0 ? input_ : activations_[l - 1].data();
                ConstView x(inData, layer.inputSize(), n);
                Eigen::Map<Matrix> a(activations_[l].data(), layer.outputSize(), n);
                auto aBlock = a.middleCols(cols.begin, cols.size);
                aBlock.noalias() = layer.weight * x.middleCols(cols.begin, cols.size);
                biasAndActivate(aBlock, layer.bias, layer.activation);
            }
        }
    }
    return output();
}

template <typename Scalar>
typename MlpPass<Scalar>::ConstView MlpPass<Scalar>::output() const {
    return ConstView(activations_.back().data(), net_->outputSize(), batch_);
}

template <typename Scalar>
void MlpPass<Scalar>::backward(const Eigen::Ref<const Matrix>& outputGradient, MlpGradients<Scalar>& grads,
                               Matrix* inputGradient) {
    const auto& layers = net_->layers;
    const Eigen::Index n = batch_;
    if (input_ == nullptr) throw std::invalid_argument("MlpPass::backward before forward");
    if (outputGradient.rows() != net_->outputSize() || outputGradient.cols() != n)
        throw std::invalid_argument("MlpPass::backward: output gradient is " + std::to_string(outputGradient.rows()) +
                                    "×" + std::to_string(outputGradient.cols()) + ", expected " +
                                    std::to_string(net_->outputSize()) + "×" + std::to_string(n));
    const std::size_t L = layers.size();
    if (grads.weight.size() != L || grads.bias.size() != L) {
        grads.weight.resize(L);
        grads.bias.resize(L);
    }
    for (std::size_t l = 0; l < L; ++l) {
        grads.weight[l].resize(layers[l].weight.rows(), layers[l].weight.cols());  // no-op when shaped
        grads.bias[l].resize(layers[l].bias.size());
    }
    if (inputGradient) inputGradient->resize(net_->inputSize(), n);
    const int T = teamSize(*net_, n, threads_);
    const Chunks columns(n, kMinColumnChunk);
#pragma omp parallel num_threads(T) if (T > 1)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        const Eigen::Index firstColumns = columns.first(t, nt), lastColumns = columns.last(t, nt);
        for (Eigen::Index c = firstColumns; c < lastColumns; ++c) {
            const Range cols = columns.chunk(c);
            Eigen::Map<Matrix> d(delta_[0].data(), net_->outputSize(), n);
            ConstView a(activations_[L - 1].data(), net_->outputSize(), n);
            auto dBlock = d.middleCols(cols.begin, cols.size);
            dBlock = outputGradient.middleCols(cols.begin, cols.size);
            multiplyDerivative(dBlock, a.middleCols(cols.begin, cols.size), layers[L - 1].activation);
        }
        int cur = 0;
        for (std::size_t li = L; li-- > 0;) {
            const auto& layer = layers[li];
            // Every thread's columns of dZ must be in place before the row-split dW.
#pragma omp barrier
            ConstView dz(delta_[cur].data(), layer.outputSize(), n);
            ConstView x(li == 0 ? input_ : activations_[li - 1].data(), layer.inputSize(), n);
            const Chunks rowChunks(layer.outputSize(), kMinRowChunk);
            for (Eigen::Index c = rowChunks.first(t, nt); c < rowChunks.last(t, nt); ++c) {
                const Range rows = rowChunks.chunk(c);
                grads.weight[li].middleRows(rows.begin, rows.size).noalias() =
                    dz.middleRows(rows.begin, rows.size) * x.transpose();
                grads.bias[li].segment(rows.begin, rows.size) = dz.middleRows(rows.begin, rows.size).rowwise().sum();
            }
            if (li > 0 || inputGradient) {
                Scalar* destData = li > 0 ? delta_[1 - cur].data() : inputGradient->data();
                Eigen::Map<Matrix> dest(destData, layer.inputSize(), n);
                for (Eigen::Index c = firstColumns; c < lastColumns; ++c) {
                    const Range cols = columns.chunk(c);
                    auto dBlock = dest.middleCols(cols.begin, cols.size);
                    dBlock.noalias() = layer.weight.transpose() * dz.middleCols(cols.begin, cols.size);
                    if (li > 0) {
                        ConstView a(activations_[li - 1].data(), layer.inputSize(), n);
                        multiplyDerivative(dBlock, a.middleCols(cols.begin, cols.size), layers[li - 1].activation);
                    }
                }
            }
            cur = 1 - cur;
        }
    }
}

// ---- loss -------------------------------------------------------------------------------------

template <typename Scalar>
double mseLoss(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& prediction,
               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& target,
               Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* gradient) {
    if (prediction.rows() != target.rows() || prediction.cols() != target.cols())
        throw std::invalid_argument("mseLoss: prediction " + std::to_string(prediction.rows()) + "×" +
                                    std::to_string(prediction.cols()) + " vs target " + std::to_string(target.rows()) +
                                    "×" + std::to_string(target.cols()));
    const double count = double(prediction.size());
    if (count == 0) {
        if (gradient) gradient->resize(prediction.rows(), prediction.cols());
        return 0.0;
    }
    double sum = 0;
    for (Eigen::Index c = 0; c < prediction.cols(); ++c) {
        double col = 0;
        for (Eigen::Index r = 0; r < prediction.rows(); ++r) {
            double d = double(prediction(r, c)) - double(target(r, c));
            col += d * d;
        }
        sum += col;
    }
    if (gradient) *gradient = (prediction - target) * Scalar(2.0 / count);
    return sum / count;
}

template double mseLoss<float>(const Eigen::Ref<const Eigen::MatrixXf>&, const Eigen::Ref<const Eigen::MatrixXf>&,
                               Eigen::MatrixXf*);
template double mseLoss<double>(const Eigen::Ref<const Eigen::MatrixXd>&, const Eigen::Ref<const Eigen::MatrixXd>&,
                                Eigen::MatrixXd*);

// ---- Adam -------------------------------------------------------------------------------------

Adam::Adam(const Mlp& net, AdamOptions options) : options_(options), m_(net.zeroGradients()), v_(net.zeroGradients()) {}

void Adam::step(Mlp& net, const MlpGradients<float>& grads, int threads) {
    const std::size_t L = net.layers.size();
    if (grads.weight.size() != L || m_.weight.size() != L)
        throw std::invalid_argument("Adam::step: gradients do not match the network");
    ++steps_;
    const double bc1 = 1.0 - std::pow(options_.beta1, double(steps_));
    const double bc2 = 1.0 - std::pow(options_.beta2, double(steps_));
    const float b1 = float(options_.beta1), b2 = float(options_.beta2);
    const float stepSize = float(options_.learningRate / bc1);
    const float invSqrtBc2 = float(1.0 / std::sqrt(bc2));
    const float eps = float(options_.epsilon);

    // Every (param, grad, m, v) array cut into chunks of kAdamChunk elements from its start, so
    // each element takes the same (vector or scalar) path at every thread count.
    constexpr Eigen::Index kAdamChunk = 16384;
    struct Slot {
        float *w, *m, *v;
        const float* g;
        Eigen::Index size;
    };
    std::vector<Slot> chunks;
    Eigen::Index total = 0;
    auto addChunks = [&](float* w, float* m, float* v, const float* g, Eigen::Index size) {
        for (Eigen::Index i = 0; i < size; i += kAdamChunk)
            chunks.push_back({w + i, m + i, v + i, g + i, std::min(kAdamChunk, size - i)});
        total += size;
    };
    for (std::size_t l = 0; l < L; ++l) {
        auto& layer = net.layers[l];
        if (grads.weight[l].size() != layer.weight.size() || grads.bias[l].size() != layer.bias.size())
            throw std::invalid_argument("Adam::step: gradient shapes do not match layer " + std::to_string(l));
        addChunks(layer.weight.data(), m_.weight[l].data(), v_.weight[l].data(), grads.weight[l].data(), layer.weight.size());
        addChunks(layer.bias.data(), m_.bias[l].data(), v_.bias[l].data(), grads.bias[l].data(), layer.bias.size());
    }
    const long count = long(chunks.size());
    const int T = total < (1 << 16) ? 1 : int(std::min<long>(resolveThreads(threads), count));
#pragma omp parallel num_threads(T) if (T > 1)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        for (long c = count * t / nt; c < count * (t + 1) / nt; ++c) {
            const Slot& s = chunks[std::size_t(c)];
            Eigen::Map<Eigen::ArrayXf> w(s.w, s.size), m(s.m, s.size), v(s.v, s.size);
            Eigen::Map<const Eigen::ArrayXf> g(s.g, s.size);
            m = b1 * m + (1.0f - b1) * g;
            v = b2 * v + (1.0f - b2) * g.square();
            w -= stepSize * m / (v.sqrt() * invSqrtBc2 + eps);
        }
    }
}

template class MlpT<float>;
template class MlpT<double>;
template class MlpPass<float>;
template class MlpPass<double>;

}  // namespace headmotion::nn
