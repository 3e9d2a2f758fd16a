// CCA by whitening: T = Cxx^-½ Cxy Cyy^-½, canonical correlations = singular values of T.
#include "headmotion/cca.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace headmotion {

namespace {

// Pseudo-inverse square root of a symmetric positive semi-definite matrix: eigenvalues below
// relTol·λmax count as zero variance and are dropped rather than blown up.
Eigen::MatrixXd pinvSqrt(const Eigen::MatrixXd& c, double relTol = 1e-10) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double top = lambda.size() ? std::max(0.0, lambda.maxCoeff()) : 0.0;
    Eigen::VectorXd s(lambda.size());
    for (Eigen::Index i = 0; i < lambda.size(); ++i)
        s(i) = (top > 0 && lambda(i) > relTol * top) ? 1.0 / std::sqrt(lambda(i)) : 0.0;
    return eig.eigenvectors() * s.asDiagonal() * eig.eigenvectors().transpose();
}

// Inverse square root with the eigenvalues clamped to at least `floor` (deep CCA: the ridge
// already keeps them away from zero; the floor only guards against rounding).
Eigen::MatrixXd clampedInvSqrt(const Eigen::MatrixXd& c, double floor) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
    Eigen::VectorXd s = eig.eigenvalues().cwiseMax(floor).cwiseSqrt().cwiseInverse();
    return eig.eigenvectors() * s.asDiagonal() * eig.eigenvectors().transpose();
}

void addRelativeRidge(Eigen::MatrixXd& c, double reg) {
    if (reg <= 0 || c.rows() == 0) return;
    const double meanVariance = c.trace() / double(c.rows());
    if (meanVariance > 0) c.diagonal().array() += reg * meanVariance;
}

void checkViews(const char* what, Eigen::Index xCols, Eigen::Index yCols) {
    if (xCols != yCols)
        throw std::invalid_argument(std::string(what) + ": the views have " + std::to_string(xCols) + " and " +
                                    std::to_string(yCols) + " frames");
    if (xCols < 2) throw std::invalid_argument(std::string(what) + ": needs at least 2 frames");
}

// Mean over the first `components` pairs of the Pearson r of the projected window (frames as
// columns); a constant projected signal correlates 0.
double projectedCorrelation(const CcaResult& p, const Eigen::MatrixXd& xw, const Eigen::MatrixXd& yw, int components) {
    double sum = 0;
    for (int k = 0; k < components; ++k) {
        const Eigen::RowVectorXd u = p.xWeights.col(k).transpose() * xw, v = p.yWeights.col(k).transpose() * yw;
        const Eigen::RowVectorXd uc = u.array() - u.mean(), vc = v.array() - v.mean();
        const double su = uc.squaredNorm(), sv = vc.squaredNorm();
        sum += su > 0 && sv > 0 ? uc.dot(vc) / std::sqrt(su * sv) : 0.0;
    }
    return sum / components;
}

}  // namespace

CcaResult cca(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, int components, double reg) {
    checkViews("cca", X.cols(), Y.cols());
    const int maxK = int(std::min(X.rows(), Y.rows()));
    if (components < 1 || components > maxK)
        throw std::invalid_argument("cca: " + std::to_string(components) + " components requested, the views allow 1.." +
                                    std::to_string(maxK));
    const double n1 = double(X.cols() - 1);
    CcaResult r;
    r.xMean = X.rowwise().mean();
    r.yMean = Y.rowwise().mean();
    const Eigen::MatrixXd xc = X.colwise() - r.xMean;
    const Eigen::MatrixXd yc = Y.colwise() - r.yMean;
    Eigen::MatrixXd cxx = xc * xc.transpose() / n1;
    Eigen::MatrixXd cyy = yc * yc.transpose() / n1;
    const Eigen::MatrixXd cxy = xc * yc.transpose() / n1;
    addRelativeRidge(cxx, reg);
    addRelativeRidge(cyy, reg);
    const Eigen::MatrixXd kx = pinvSqrt(cxx), ky = pinvSqrt(cyy);
    const Eigen::MatrixXd t = kx * cxy * ky;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(t, Eigen::ComputeThinU | Eigen::ComputeThinV);
    r.correlations = svd.singularValues().head(components).cwiseMin(1.0).cwiseMax(0.0);
    r.xWeights = kx * svd.matrixU().leftCols(components);
    r.yWeights = ky * svd.matrixV().leftCols(components);
    return r;
}

LocalCcaResult localCca(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const LocalCcaOptions& options) {
    if (X.cols() != Y.cols())
        throw std::invalid_argument("localCca: the views have " + std::to_string(X.cols()) + " and " +
                                    std::to_string(Y.cols()) + " frames");
    if (options.window < 2 || options.hop < 1)
        throw std::invalid_argument("localCca: window must be ≥ 2 and hop ≥ 1");
    const int maxK = int(std::min(X.rows(), Y.rows()));
    if (options.components < 1 || options.components > maxK)
        throw std::invalid_argument("localCca: " + std::to_string(options.components) +
                                    " components requested, the views allow 1.." + std::to_string(maxK));
    if (options.mask && Eigen::Index(options.mask->size()) != X.cols())
        throw std::invalid_argument("localCca: the mask has " + std::to_string(options.mask->size()) +
                                    " frames, the views " + std::to_string(X.cols()));
    if (const CcaResult* p = options.projection;
        p && (p->xWeights.rows() != X.rows() || p->yWeights.rows() != Y.rows() || p->xWeights.cols() < options.components ||
              p->yWeights.cols() < options.components))
        throw std::invalid_argument("localCca: the projection is " + std::to_string(p->xWeights.rows()) + "/" +
                                    std::to_string(p->yWeights.rows()) + "-dimensional with " + std::to_string(p->xWeights.cols()) +
                                    " pairs, the views " + std::to_string(X.rows()) + "/" + std::to_string(Y.rows()) +
                                    "-dimensional with " + std::to_string(options.components) + " components asked");
    LocalCcaResult result;
    result.minFrames = options.minFrames > 0
                           ? options.minFrames
                           : std::max<int>(options.window / 2, int(X.rows() + Y.rows() + 2));
    result.minFrames = std::max(result.minFrames, 2);
    const long frames = long(X.cols());
    std::vector<Eigen::Index> used;
    used.reserve(std::size_t(options.window));
    Eigen::MatrixXd xw, yw;
    for (long start = 0; start + options.window <= frames; start += options.hop) {
        used.clear();
        for (long f = start; f < start + options.window; ++f)
            if (!options.mask || (*options.mask)[std::size_t(f)]) used.push_back(f);
        if (int(used.size()) < result.minFrames) {
            ++result.windowsSkipped;
            continue;
        }
        xw.resize(X.rows(), Eigen::Index(used.size()));
        yw.resize(Y.rows(), Eigen::Index(used.size()));
        for (std::size_t j = 0; j < used.size(); ++j) {
            xw.col(Eigen::Index(j)) = X.col(used[j]);
            yw.col(Eigen::Index(j)) = Y.col(used[j]);
        }
        result.scores.push_back(options.projection ? projectedCorrelation(*options.projection, xw, yw, options.components)
                                                   : cca(xw, yw, options.components, options.reg).correlations.mean());
        result.windowStarts.push_back(start);
        result.framesUsed.push_back(int(used.size()));
    }
    double sum = 0;
    for (double s : result.scores) sum += s;
    result.mean = result.scores.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / double(result.scores.size());
    return result;
}

double deepCca(const Eigen::Ref<const Eigen::MatrixXd>& H1, const Eigen::Ref<const Eigen::MatrixXd>& H2,
               const DeepCcaOptions& options, Eigen::MatrixXd* gradH1) {
    checkViews("deepCca", H1.cols(), H2.cols());
    const Eigen::Index o1 = H1.rows(), o2 = H2.rows(), m = H1.cols();
    const Eigen::Index k = std::min<Eigen::Index>({Eigen::Index(std::max(1, options.components)), o1, o2});
    const double m1 = double(m - 1);
    const Eigen::MatrixXd h1 = H1.colwise() - H1.rowwise().mean();
    const Eigen::MatrixXd h2 = H2.colwise() - H2.rowwise().mean();
    Eigen::MatrixXd s11 = h1 * h1.transpose() / m1;
    Eigen::MatrixXd s22 = h2 * h2.transpose() / m1;
    s11.diagonal().array() += options.r1;
    s22.diagonal().array() += options.r2;
    const Eigen::MatrixXd s12 = h1 * h2.transpose() / m1;
    const Eigen::MatrixXd k11 = clampedInvSqrt(s11, options.eigenvalueFloor);
    const Eigen::MatrixXd k22 = clampedInvSqrt(s22, options.eigenvalueFloor);
    const Eigen::MatrixXd t = k11 * s12 * k22;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(t, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd u = svd.matrixU().leftCols(k), v = svd.matrixV().leftCols(k);
    const Eigen::VectorXd d = svd.singularValues().head(k);
    const double value = d.sum();
    if (gradH1) {
        const Eigen::MatrixXd nabla12 = k11 * u * v.transpose() * k22;                 // o1 × o2
        const Eigen::MatrixXd nabla11 = -0.5 * k11 * u * d.asDiagonal() * u.transpose() * k11;  // o1 × o1
        *gradH1 = (2.0 * nabla11 * h1 + nabla12 * h2) / m1;
    }
    return value;
}

double deepCca(const Eigen::Ref<const Eigen::MatrixXf>& H1, const Eigen::Ref<const Eigen::MatrixXf>& H2,
               const DeepCcaOptions& options, Eigen::MatrixXf* gradH1) {
    const Eigen::MatrixXd h1 = H1.cast<double>(), h2 = H2.cast<double>();
    if (!gradH1) return deepCca(h1, h2, options, nullptr);
    Eigen::MatrixXd g;
    const double value = deepCca(h1, h2, options, &g);
    *gradH1 = g.cast<float>();
    return value;
}

}  // namespace headmotion
