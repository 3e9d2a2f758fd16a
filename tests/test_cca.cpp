// CCA: against an independent numpy computation, on pairs with a known correlation, and the
// deep-CCA objective's analytic gradient against finite differences.
#include <gtest/gtest.h>
#include "build_paths.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "headmotion/cca.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::gaussian;
using headmotion::test::TempDir;

namespace {

// Y = ρ·X + sqrt(1 − ρ²)·N, per dimension: canonical correlations ρ (sorted).
void correlatedPair(Eigen::Index n, const std::vector<double>& rho, std::uint64_t seed, Eigen::MatrixXd& x,
                    Eigen::MatrixXd& y) {
    const Eigen::Index d = Eigen::Index(rho.size());
    x = gaussian(d, n, seed);
    const Eigen::MatrixXd noise = gaussian(d, n, seed + 1);
    y.resize(d, n);
    for (Eigen::Index i = 0; i < d; ++i) y.row(i) = rho[i] * x.row(i) + std::sqrt(1 - rho[i] * rho[i]) * noise.row(i);
}

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return (a - b).norm() / std::max({a.norm(), b.norm(), 1e-300});
}

Eigen::MatrixXd numericGradient(const Eigen::MatrixXd& h1, const Eigen::MatrixXd& h2, const DeepCcaOptions& o,
                                double step) {
    Eigen::MatrixXd h = h1, g(h1.rows(), h1.cols());
    for (Eigen::Index i = 0; i < h.size(); ++i) {
        const double keep = h.data()[i];
        h.data()[i] = keep + step;
        const double up = deepCca(h, h2, o);
        h.data()[i] = keep - step;
        const double down = deepCca(h, h2, o);
        h.data()[i] = keep;
        g.data()[i] = (up - down) / (2 * step);
    }
    return g;
}

}  // namespace

TEST(Cca, GlobalAndLocalMatchAnIndependentNumpyComputation) {
    const std::string python = "/usr/bin/python3";
    const std::string script = std::string(HEADMOTION_TEST_DATA) + "/cca_reference.py";
    if (!test::fileExists(python)) GTEST_SKIP() << "no /usr/bin/python3";
    // 6-d against 3-d with shared structure plus noise; some frames masked out.
    const Eigen::Index n = 1200;
    Eigen::MatrixXd x = gaussian(6, n, 1), y(3, n);
    const Eigen::MatrixXd mix = gaussian(3, 6, 2);
    y = 0.4 * mix * x + gaussian(3, n, 3);
    x.row(5) += 0.5 * x.row(0);  // correlated dimensions
    std::vector<bool> mask(static_cast<std::size_t>(n));
    for (Eigen::Index f = 0; f < n; ++f) mask[std::size_t(f)] = (f / 37) % 3 != 0 && !(f >= 700 && f < 880);
    LocalCcaOptions opt;
    opt.window = 300;
    opt.hop = 150;
    opt.reg = 0;
    opt.mask = &mask;
    const LocalCcaResult local = localCca(x, y, opt);
    const CcaResult global = cca(x, y, 3, 0.0);

    TempDir tmp;
    std::ostringstream data;
    data.precision(17);
    data << x.rows() << " " << y.rows() << " " << n << " " << opt.window << " " << opt.hop << " " << local.minFrames
         << "\n";
    for (const Eigen::MatrixXd* m : {&x, &y})
        for (Eigen::Index r = 0; r < m->rows(); ++r) {
            for (Eigen::Index c = 0; c < n; ++c) data << (*m)(r, c) << " ";
            data << "\n";
        }
    for (bool b : mask) data << (b ? 1 : 0) << " ";
    data << "\n";
    test::writeFile(tmp.file("data.txt"), data.str());
    const auto r = test::run(python + " " + test::shellQuote(script) + " " + test::shellQuote(tmp.file("data.txt")));
    ASSERT_EQ(r.exitCode, 0) << r.err;

    std::istringstream out(r.out);
    std::string line;
    std::getline(out, line);
    std::istringstream g(line);
    for (int k = 0; k < 3; ++k) {
        double v;
        g >> v;
        EXPECT_NEAR(global.correlations(k), v, 1e-6) << "component " << k;
    }
    std::vector<long> starts;
    std::vector<int> used;
    std::vector<double> scores;
    for (long s; out >> s;) {
        int u;
        double v;
        out >> u >> v;
        starts.push_back(s);
        used.push_back(u);
        scores.push_back(v);
    }
    EXPECT_EQ(local.windowStarts, starts);
    EXPECT_EQ(local.framesUsed, used);
    ASSERT_EQ(local.scores.size(), scores.size());
    for (std::size_t i = 0; i < scores.size(); ++i) EXPECT_NEAR(local.scores[i], scores[i], 1e-6) << "window " << i;
    // The masked-out stretch 700..879 leaves windows 600 and 750 with too few frames.
    EXPECT_EQ(local.windowsSkipped, 7 - int(scores.size()));
    EXPECT_GE(local.windowsSkipped, 1);
}

TEST(Cca, KnownCorrelationIsRecovered) {
    Eigen::MatrixXd x, y;
    correlatedPair(60000, {0.8, 0.5, 0.2}, 10, x, y);
    const CcaResult g = cca(x, y, 3);
    EXPECT_NEAR(g.correlations(0), 0.8, 0.01);
    EXPECT_NEAR(g.correlations(1), 0.5, 0.01);
    EXPECT_NEAR(g.correlations(2), 0.2, 0.01);
    // The canonical variates of the first pair correlate by the first canonical correlation.
    const Eigen::RowVectorXd u = g.xWeights.col(0).transpose() * (x.colwise() - g.xMean);
    const Eigen::RowVectorXd v = g.yWeights.col(0).transpose() * (y.colwise() - g.yMean);
    const double corr = (u.array() * v.array()).sum() / std::sqrt(u.squaredNorm() * v.squaredNorm());
    EXPECT_NEAR(corr, g.correlations(0), 1e-4);

    // Local: 200 non-overlapping 300-frame windows; first correlation ≈ 0.8 (biased up slightly
    // by fitting 3×3 directions in 300 frames), mean of all three ≈ 0.5.
    LocalCcaOptions opt;
    const LocalCcaResult first = localCca(x, y, opt);
    EXPECT_EQ(first.scores.size(), 200u);
    EXPECT_EQ(first.windowsSkipped, 0);
    EXPECT_NEAR(first.mean, 0.8, 0.02);
    opt.components = 3;
    const LocalCcaResult all = localCca(x, y, opt);
    EXPECT_NEAR(all.mean, 0.5, 0.03);
    // Independent noise gives a small first correlation, not 0: that is the chance level.
    correlatedPair(30000, {0.0, 0.0, 0.0}, 20, x, y);
    const LocalCcaResult chance = localCca(x, y, {});
    EXPECT_GT(chance.mean, 0.05);
    EXPECT_LT(chance.mean, 0.3);
}

TEST(Cca, DegenerateDimensionsStayFiniteAndBounded) {
    Eigen::MatrixXd x = gaussian(4, 500, 30), y = gaussian(2, 500, 31);
    x.row(1).setConstant(3.0);  // no variance
    x.row(3) = x.row(0);        // duplicate
    y.row(1) = 0.9 * x.row(0) + 0.1 * y.row(1);
    const CcaResult g = cca(x, y, 2, 0.0);
    EXPECT_TRUE(g.correlations.allFinite());
    EXPECT_LE(g.correlations.maxCoeff(), 1.0);
    EXPECT_GT(g.correlations(0), 0.99);
    // Windows shorter than the frames: no window, NaN mean, nothing skipped.
    LocalCcaOptions opt;
    opt.window = 600;
    const LocalCcaResult none = localCca(x, y, opt);
    EXPECT_TRUE(none.scores.empty());
    EXPECT_TRUE(std::isnan(none.mean));
    // A mask that drops a whole window: skipped and counted.
    std::vector<bool> mask(500, true);
    for (int f = 250; f < 500; ++f) mask[std::size_t(f)] = false;
    opt.window = 250;
    opt.hop = 250;
    opt.mask = &mask;
    const LocalCcaResult masked = localCca(x, y, opt);
    EXPECT_EQ(masked.windowStarts, (std::vector<long>{0}));
    EXPECT_EQ(masked.windowsSkipped, 1);
}

TEST(DeepCca, GradientMatchesFiniteDifferences) {
    const Eigen::MatrixXd h2 = gaussian(3, 60, 40);
    Eigen::MatrixXd h1 = gaussian(5, 60, 41);
    h1.row(0) += 0.7 * h2.row(0);
    h1.row(2) += 0.4 * h2.row(1);
    DeepCcaOptions o;
    Eigen::MatrixXd grad;
    const double value = deepCca(h1, h2, o, &grad);
    EXPECT_GT(value, 0.5);
    EXPECT_LT(value, 3.0);
    EXPECT_LT(relativeError(grad, numericGradient(h1, h2, o, 1e-6)), 1e-5);
    // Fewer components than the rank: the top-k part only.
    o.components = 2;
    deepCca(h1, h2, o, &grad);
    EXPECT_LT(relativeError(grad, numericGradient(h1, h2, o, 1e-6)), 1e-5);
}

TEST(DeepCca, GradientMatchesFiniteDifferencesOnANearlySingularBottleneck) {
    const Eigen::MatrixXd h2 = gaussian(3, 80, 50);
    Eigen::MatrixXd h1 = gaussian(6, 80, 51);
    h1.row(0) = h2.row(0) + 0.3 * h1.row(0);
    h1.row(1) = h1.row(0) + 1e-6 * h1.row(1);  // nearly collinear with row 0
    h1.row(2) *= 1e-5;                        // almost no variance
    h1.row(3).setConstant(0.25);              // none at all
    DeepCcaOptions o;
    Eigen::MatrixXd grad;
    const double value = deepCca(h1, h2, o, &grad);
    ASSERT_TRUE(std::isfinite(value));
    ASSERT_TRUE(grad.allFinite());
    EXPECT_LT(relativeError(grad, numericGradient(h1, h2, o, 1e-7)), 1e-5);
}

TEST(DeepCca, ValueIsTheSumOfCanonicalCorrelationsForATinyRidge) {
    Eigen::MatrixXd x, y;
    correlatedPair(5000, {0.9, 0.6, 0.3}, 60, x, y);
    Eigen::MatrixXd h1(5, 5000);
    h1 << x, gaussian(2, 5000, 61);
    DeepCcaOptions o;
    o.r1 = o.r2 = 1e-12;
    EXPECT_NEAR(deepCca(h1, y, o), cca(h1, y, 3, 0.0).correlations.sum(), 1e-8);
}

TEST(DeepCca, ConstantBottleneckGivesZeroAndAFiniteGradient) {
    const Eigen::MatrixXd h2 = gaussian(3, 600, 70);
    for (double c : {0.0, 0.7}) {
        Eigen::MatrixXd h1 = Eigen::MatrixXd::Constant(30, 600, c), grad;
        const double value = deepCca(h1, h2, {}, &grad);
        EXPECT_NEAR(value, 0.0, 1e-12);
        EXPECT_TRUE(grad.allFinite());
        Eigen::MatrixXf gradF;
        const double valueF = deepCca(h1.cast<float>(), h2.cast<float>(), {}, &gradF);
        EXPECT_NEAR(valueF, 0.0, 1e-12);
        EXPECT_TRUE(gradF.allFinite());
    }
}

TEST(DeepCca, FloatViewsGiveTheDoubleResult) {
    const Eigen::MatrixXf h1 = gaussian(30, 512, 80).cast<float>(), h2 = gaussian(3, 512, 81).cast<float>();
    Eigen::MatrixXf gf;
    Eigen::MatrixXd gd;
    const double vf = deepCca(h1, h2, {}, &gf);
    const double vd = deepCca(h1.cast<double>().eval(), h2.cast<double>().eval(), {}, &gd);
    EXPECT_DOUBLE_EQ(vf, vd);
    EXPECT_LT(relativeError(gf.cast<double>(), gd), 1e-6);
    EXPECT_THROW(deepCca(h1, h2.leftCols(100), {}), std::invalid_argument);
}
