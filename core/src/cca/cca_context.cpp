#include "headmotion/cca_context.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace headmotion {

nn::Mlp makeContextFilter(int bottleneck, int context) {
    nn::Mlp taps;
    nn::DenseLayer<float> layer;
    layer.weight = Eigen::MatrixXf::Zero(bottleneck, 2 * context + 1);
    layer.weight.col(context).setOnes();
    layer.bias = Eigen::VectorXf::Zero(bottleneck);
    layer.activation = nn::Activation::Linear;
    taps.layers.push_back(std::move(layer));
    return taps;
}

template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> applyContextFilter(
    const nn::DenseLayer<Scalar>& taps, const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& code,
    Eigen::Index first, Eigen::Index count) {
    const int k = contextOf(taps);
    const Eigen::Index n = code.cols();
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> h = taps.bias.replicate(1, count);
    for (Eigen::Index i = 0; i < count; ++i)
        for (int j = 0; j <= 2 * k; ++j) {
            const Eigen::Index f = std::clamp<Eigen::Index>(first + i + j - k, 0, n - 1);
            h.col(i).array() += taps.weight.col(j).array() * code.col(f).array();
        }
    return h;
}

template <typename Scalar>
void contextFilterBackward(const nn::DenseLayer<Scalar>& taps,
                           const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& code, Eigen::Index first,
                           Eigen::Index count, const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& hGradient,
                           Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& codeGradient,
                           nn::MlpGradients<Scalar>& grads) {
    const int k = contextOf(taps);
    const Eigen::Index n = code.cols();
    auto& dW = grads.weight[0];
    grads.bias[0] += hGradient.rowwise().sum();
    for (Eigen::Index i = 0; i < count; ++i)
        for (int j = 0; j <= 2 * k; ++j) {
            const Eigen::Index f = std::clamp<Eigen::Index>(first + i + j - k, 0, n - 1);
            codeGradient.col(f).array() += taps.weight.col(j).array() * hGradient.col(i).array();
            dW.col(j).array() += code.col(f).array() * hGradient.col(i).array();
        }
}

template Eigen::MatrixXf applyContextFilter<float>(const nn::DenseLayer<float>&, const Eigen::MatrixXf&, Eigen::Index,
                                                   Eigen::Index);
template Eigen::MatrixXd applyContextFilter<double>(const nn::DenseLayer<double>&, const Eigen::MatrixXd&, Eigen::Index,
                                                    Eigen::Index);
template void contextFilterBackward<float>(const nn::DenseLayer<float>&, const Eigen::MatrixXf&, Eigen::Index,
                                           Eigen::Index, const Eigen::MatrixXf&, Eigen::MatrixXf&,
                                           nn::MlpGradients<float>&);
template void contextFilterBackward<double>(const nn::DenseLayer<double>&, const Eigen::MatrixXd&, Eigen::Index,
                                            Eigen::Index, const Eigen::MatrixXd&, Eigen::MatrixXd&,
                                            nn::MlpGradients<double>&);

namespace {

constexpr int kNearZeroFrames = 3;  // 30 ms
constexpr int kSlackFrames = 10;    // 100 ms
constexpr double kEvidence = 1.5;   // times the chance peak

// A curve "auto" counts: a peak well above chance, away from lag 0.
bool counts(const LagCurve& c) {
    return !c.r.empty() && std::abs(c.peakR()) >= kEvidence * c.chancePeak && std::abs(c.lagFrames[std::size_t(c.peak)]) > kNearZeroFrames;
}

}  // namespace

int couplingLagFrames(const std::vector<LagCurve>& curves) {
    const LagCurve* best = nullptr;
    for (const LagCurve& c : curves)
        if (counts(c) && (!best || std::abs(c.peakR()) / c.chancePeak > std::abs(best->peakR()) / best->chancePeak)) best = &c;
    return best ? best->lagFrames[std::size_t(best->peak)] : 0;
}

int chooseCcaContext(const std::vector<LagCurve>& curves, std::string* why) {
    int k = 0;
    const LagCurve* deciding = nullptr;
    for (const LagCurve& c : curves) {
        if (!counts(c)) continue;
        const int lag = std::abs(c.lagFrames[std::size_t(c.peak)]);
        const int want = std::min(kMaxCcaContext, lag + kSlackFrames);
        if (want > k) k = want, deciding = &c;
    }
    if (why) {
        char line[200];
        if (deciding)
            std::snprintf(line, sizeof line, "cca_context auto: K = %d frames (%s %s peaks at %+.0f ms, r %+.3f against a chance peak of %.3f)", k,
                          deciding->feature.c_str(), deciding->axis.c_str(), deciding->peakLagMs(), deciding->peakR(), deciding->chancePeak);
        else
            std::snprintf(line, sizeof line, "cca_context auto: K = 0 (no lag curve peaks at 1.5 times its chance peak more than 30 ms from 0)");
        *why = line;
    }
    return k;
}

}  // namespace headmotion
