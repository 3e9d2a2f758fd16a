// The lag-aware CCA view of the CCCAE (config key cccae.cca_context = K, default 0 = the
// paper's same-frame CCA term): the deep-CCA term pairs the motion at frame t with
//     h(t) = b + Σ_{j=0..2K} taps(:, j) ⊙ code(t + j − K)        (per bottleneck unit)
// i.e. every bottleneck unit through its own learned temporal filter over ±K frames, edge frames
// repeated at the ends of a sequence (as the regression's context windows do).
//
// Why a learned filter per unit and not the stacked bottleneck: the stacked code of ±K frames
// has (2K+1)·30 dimensions (1230 at K = 20), more than a CCA batch has frames, and a batch CCA
// of a view that wide is near 1 whatever the data; the filter keeps the CCA's view 30-d and adds
// only 30·(2K+1) weights. A unit's filter can select a delay (a single tap) or smooth over one,
// and different units may take different delays (several axes coupled at different lags).
//
// The filter's weights ride in a one-layer linear nn::MlpT (weight: bottleneck × (2K+1), bias:
// bottleneck) so that the training loop's Adam, best-epoch keeping and the model file treat it
// as any other net. It starts as the identity (tap K = 1): h = code.
//
//   nn::Mlp taps = makeContextFilter(30, 20);
//   Eigen::MatrixXf h = applyContextFilter(taps.layers[0], code, 0, code.cols());
//   contextFilterBackward(taps.layers[0], code, 0, code.cols(), dH, dCode, grads);  // dCode +=
//
// chooseCcaContext turns the training split's lag analysis (lag.h) into K for "auto".
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "headmotion/lag.h"
#include "headmotion/nn.h"

namespace headmotion {

inline constexpr int kMaxCcaContext = 50;  // ±500 ms: "auto" never goes further (config.h)

// The identity filter for a `bottleneck`-unit code over ±context frames.
nn::Mlp makeContextFilter(int bottleneck, int context);
// K of a filter (its weight has 2K+1 columns).
template <typename Scalar>
int contextOf(const nn::DenseLayer<Scalar>& taps) {
    return (taps.inputSize() - 1) / 2;
}

// h for the frames [first, first + count) of `code` (bottleneck × n: consecutive frames of one
// sequence); neighbours outside [0, n) are the edge frames. bottleneck × count.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> applyContextFilter(
    const nn::DenseLayer<Scalar>& taps, const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& code,
    Eigen::Index first, Eigen::Index count);

// Given dLoss/dh for those frames (bottleneck × count), ADDS dLoss/dcode into `codeGradient`
// (bottleneck × n, the shape of `code`) and ADDS dLoss/dtaps into grads.weight[0], grads.bias[0].
template <typename Scalar>
void contextFilterBackward(const nn::DenseLayer<Scalar>& taps,
                           const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& code, Eigen::Index first,
                           Eigen::Index count, const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& hGradient,
                           Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& codeGradient,
                           nn::MlpGradients<Scalar>& grads);

// "auto": K from the training split's lag curves. A curve counts when its peak |r| is at least
// 1.5 times its chance peak (LagCurve::chancePeak, the 95th percentile of the largest |r| over
// lags of 20 shifted motions; of 9 curves about one clears it barely by chance: measured, 1.03
// and 1.04 times on a lag-200 corpus whose planted curves reach 7-11 times) and its peak lies
// more than 30 ms from 0 (the same-frame term covers a lag within the 25 ms frame); K is the largest
// such |peak lag| in frames plus 10 (100 ms of slack beyond the peak: a coupling through a
// smoothed envelope spreads over the frames before it), at most kMaxCcaContext; 0 when no curve
// counts. `why` gets one line for the log.
int chooseCcaContext(const std::vector<LagCurve>& curves, std::string* why = nullptr);
// The lag (frames, signed) of the curve with the strongest evidence of those "auto" counts (the
// largest |peak r| / chance peak); 0 when none counts. Table 1's lagged rows use it.
int couplingLagFrames(const std::vector<LagCurve>& curves);

}  // namespace headmotion
