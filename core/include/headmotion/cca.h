// Canonical correlation analysis: global, local (per window), and the deep-CCA objective with
// its analytic gradient for training the CCCAE bottleneck.
//
// Frames are COLUMNS (dims × frames); both views must have the same number of frames.
//
//     CcaResult g = cca(X, Y, 3, 1e-6);                  // g.correlations(0) is the first
//     LocalCcaOptions o;  o.mask = &speaking;            // 300-frame windows, hop 300
//     LocalCcaResult l = localCca(X, Y, o);              // l.mean, l.scores, l.windowStarts
//     o.projection = &g;  localCca(X, Y, o);             // g's pair, correlated per window
//     double v = deepCca(code, motion, {}, &dCode);      // value and dValue/dCode
//
// Regularisation in cca()/localCca() is relative: reg·(trace(C)/d)·I is added to each view's
// covariance C (d its dimension), so it does not depend on the units of the features. Directions
// with (numerically) zero variance are left out (pseudo-inverse square root), so a constant or
// duplicated dimension does not make correlations exceed 1. With reg = 0 the correlations are the
// classical ones (singular values of Qxᵀ·Qy for the QR factors of the centred views).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace headmotion {

struct CcaResult {
    Eigen::VectorXd correlations;  // canonical correlations, descending, in [0, 1]
    Eigen::MatrixXd xWeights;      // dimX × k: canonical directions, xWeightsᵀ·(x − xMean)
    Eigen::MatrixXd yWeights;      // dimY × k
    Eigen::VectorXd xMean, yMean;
};

// Global CCA with `components` (≤ min(dimX, dimY)) canonical pairs; std::invalid_argument if
// the frame counts differ or there are fewer than 2 frames.
CcaResult cca(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, int components, double reg = 1e-6);

struct LocalCcaOptions {
    int window = 300;                        // frames (3 s at 100 Hz, the paper's)
    int hop = 300;                           // frames between window starts (non-overlapping)
    int components = 1;                      // score = mean of the first `components` correlations
    double reg = 1e-6;                       // relative ridge, as in cca()
    const std::vector<bool>* mask = nullptr; // frames to use (e.g. speaking); others are dropped
    int minFrames = 0;                       // windows with fewer usable frames are skipped;
                                             // 0 = max(window/2, dimX + dimY + 2)
    // A canonical pair fitted elsewhere (on the whole stretch, or on a training split): when set,
    // a window's score is the mean over its first `components` pairs of the signed Pearson
    // correlation of xWeights.col(k)ᵀ·x and yWeights.col(k)ᵀ·y over the window's usable frames
    // (0 where either projected signal is constant), instead of a CCA refitted in the window.
    const CcaResult* projection = nullptr;
};

struct LocalCcaResult {
    std::vector<double> scores;              // one per evaluated window
    std::vector<long> windowStarts;          // first frame of each evaluated window
    std::vector<int> framesUsed;             // usable frames in each evaluated window
    int windowsSkipped = 0;                  // too few usable frames
    double mean = 0;                         // mean of scores; NaN when no window was evaluated
    int minFrames = 0;                       // the threshold actually used
};

// Windows [s, s + window) for s = 0, hop, 2·hop, … while s + window ≤ frames.
// std::invalid_argument for mismatched views, bad options, or a projection whose dimensions or
// component count do not fit the views.
LocalCcaResult localCca(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const LocalCcaOptions& options = {});

// ---- deep CCA (DESIGN.md "Deep-CCA term") -----------------------------------------------------

struct DeepCcaOptions {
    int components = 3;             // k: sum of the top k singular values of T
    double r1 = 1e-4;               // ridge on the bottleneck covariance (absolute)
    double r2 = 1e-4;               // ridge on the motion covariance
    double eigenvalueFloor = 1e-9;  // eigenvalues are clamped to at least this before ^-1/2
};

// Deep-CCA objective on one batch: H1 (o1 × m, the learned view), H2 (o2 × m, the data view).
// Centres both over the batch, Σ11 = H̄1·H̄1ᵀ/(m−1) + r1·I, Σ22 likewise, Σ12 = H̄1·H̄2ᵀ/(m−1),
// T = Σ11^-½ Σ12 Σ22^-½ = U·D·Vᵀ; value = sum of the top k singular values. If `gradH1` is
// given it receives ∂value/∂H1 = (2·∇11·H̄1 + ∇12·H̄2)/(m−1) with ∇12 = Σ11^-½ U Vᵀ Σ22^-½,
// ∇11 = −½ Σ11^-½ U D Uᵀ Σ11^-½ (top-k parts). All in double. A constant H1 gives value 0 and a
// finite gradient. std::invalid_argument if m < 2 or the frame counts differ.
double deepCca(const Eigen::Ref<const Eigen::MatrixXd>& H1, const Eigen::Ref<const Eigen::MatrixXd>& H2,
               const DeepCcaOptions& options, Eigen::MatrixXd* gradH1 = nullptr);
// The same on float views (the network's bottleneck and the motion batch); computed in double,
// gradient returned in float.
double deepCca(const Eigen::Ref<const Eigen::MatrixXf>& H1, const Eigen::Ref<const Eigen::MatrixXf>& H2,
               const DeepCcaOptions& options, Eigen::MatrixXf* gradH1 = nullptr);

}  // namespace headmotion
