// The three local-CCA definitions (metrics.h LocalCcaFit): 'sequence' and 'train' against an
// independent numpy computation, a planted correlation recovered, 'train' out of sample, and the
// option and config errors.
#include <gtest/gtest.h>
#include "build_paths.h"

#include <cmath>
#include <sstream>

#include "headmotion/metrics.h"
#include "headmotion/pooled.h"
#include "headmotion/seed.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::TempDir;

namespace {

// Smooth noise (two one-pole low-passes at about 1 Hz), d × n, unit SD per row.
Eigen::MatrixXd smooth(Eigen::Index d, Eigen::Index n, uint64_t seed) {
    Rng rng(seed, 0x5300);
    Eigen::MatrixXd x(d, n);
    const double a = 0.94;
    for (Eigen::Index r = 0; r < d; ++r) {
        double s1 = 0, s2 = 0;
        for (Eigen::Index t = -500; t < n; ++t) {
            s1 = a * s1 + (1 - a) * rng.normal();
            s2 = a * s2 + (1 - a) * s1;
            if (t >= 0) x(r, t) = s2;
        }
        const double mean = x.row(r).mean();
        x.row(r).array() -= mean;
        x.row(r) /= std::sqrt(x.row(r).squaredNorm() / double(n));
    }
    return x;
}

// x = [u, a, b], y = [ρu + √(1 − ρ²)e, c, d] with every row independent smooth noise: the first
// canonical pair is (u, y0) with correlation ρ; then both views are mixed by fixed matrices.
void plantedPair(Eigen::Index n, double rho, uint64_t seed, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
    const Eigen::MatrixXd s = smooth(6, n, seed);
    x = s.topRows(3);
    y = s.bottomRows(3);
    y.row(0) = rho * x.row(0) + std::sqrt(1 - rho * rho) * y.row(0);
    Eigen::Matrix3d mx, my;
    mx << 1, 0.3, -0.2, 0.1, 1, 0.4, -0.3, 0.2, 1;
    my << 0.8, -0.1, 0.3, 0.2, 1.1, 0, 0.1, -0.4, 0.9;
    x = mx * x;
    y = my * y;
}

void writeRows(std::ostream& o, const Eigen::MatrixXd& m) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        for (Eigen::Index c = 0; c < m.cols(); ++c) o << m(r, c) << " ";
        o << "\n";
    }
}

void writeMask(std::ostream& o, const FrameMask& m) {
    for (uint8_t b : m) o << int(b) << " ";
    o << "\n";
}

// The signed Pearson r of u and v over the window's masked frames, by hand.
double pearson(const Eigen::RowVectorXd& u, const Eigen::RowVectorXd& v) {
    const double mu = u.mean(), mv = v.mean();
    double suv = 0, suu = 0, svv = 0;
    for (Eigen::Index i = 0; i < u.size(); ++i) {
        suv += (u(i) - mu) * (v(i) - mv);
        suu += (u(i) - mu) * (u(i) - mu);
        svv += (v(i) - mv) * (v(i) - mv);
    }
    return suv / std::sqrt(suu * svv);
}

}  // namespace

TEST(LocalCcaFit, SequenceAndTrainMatchAnIndependentNumpyComputation) {
    const std::string python = "/usr/bin/python3";  // installed by scripts/setup.sh with numpy
    ASSERT_TRUE(test::fileExists(python));
    const Eigen::Index n = 2100, nt = 3000;
    Eigen::MatrixXd x, y, xt, yt;
    plantedPair(n, 0.5, 11, x, y);
    plantedPair(nt, 0.6, 12, xt, yt);
    FrameMask mask(static_cast<std::size_t>(n)), maskT(static_cast<std::size_t>(nt));
    for (Eigen::Index f = 0; f < n; ++f) mask[std::size_t(f)] = (f / 41) % 4 != 0 && !(f >= 900 && f < 1100);
    for (Eigen::Index f = 0; f < nt; ++f) maskT[std::size_t(f)] = (f / 53) % 5 != 0;
    MetricOptions o;
    o.reg = 0;
    o.hop = 200;
    o.bootstrap = 1;
    const std::vector<Stretch> training = {{&xt, &yt, &maskT}};
    const std::vector<Stretch> scored = {{&x, &y, &mask, &training}};
    o.fit = LocalCcaFit::kSequence;
    const LocalCcaSummary sequence = pooledLocalCca(scored, o);
    o.fit = LocalCcaFit::kTrain;
    const LocalCcaSummary train = pooledLocalCca(scored, o);
    ASSERT_GE(sequence.windowScores.size(), 8u);

    TempDir tmp;
    std::ostringstream data;
    data.precision(17);
    data << 3 << " " << 3 << " " << n << " " << o.window << " " << o.hop << " " << std::max(o.window / 2, 8) << " " << nt << "\n";
    writeRows(data, x);
    writeRows(data, y);
    writeMask(data, mask);
    writeRows(data, xt);
    writeRows(data, yt);
    writeMask(data, maskT);
    test::writeFile(tmp.file("data.txt"), data.str());
    const std::string script = std::string(HEADMOTION_TEST_DATA) + "/local_cca_fit_reference.py";
    const auto r = test::run(python + " " + test::shellQuote(script) + " " + test::shellQuote(tmp.file("data.txt")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::istringstream out(r.out);
    std::size_t seen[2] = {0, 0};
    std::string fit;
    long start;
    double value;
    while (out >> fit >> start >> value) {
        const LocalCcaSummary& mine = fit == "sequence" ? sequence : train;
        std::size_t& i = seen[fit == "sequence" ? 0 : 1];
        ASSERT_LT(i, mine.windowScores.size()) << fit;
        EXPECT_EQ(mine.windowStarts[i], start) << fit;
        EXPECT_NEAR(mine.windowScores[i], value, 1e-9) << fit << " window at " << start;
        ++i;
    }
    EXPECT_EQ(seen[0], sequence.windowScores.size());
    EXPECT_EQ(seen[1], train.windowScores.size());
}

TEST(LocalCcaFit, SequenceAndTrainRecoverAPlantedCorrelation) {
    // 200 windows of smooth motion whose first canonical pair correlates 0.3 and 0.6.
    for (double rho : {0.3, 0.6}) {
        Eigen::MatrixXd x, y, xt, yt;
        plantedPair(60000, rho, 21, x, y);
        plantedPair(30000, rho, 22, xt, yt);
        const std::vector<Stretch> training = {{&xt, &yt, nullptr}};
        const std::vector<Stretch> scored = {{&x, &y, nullptr, &training}};
        MetricOptions o;
        o.bootstrap = 1;
        o.fit = LocalCcaFit::kSequence;
        EXPECT_NEAR(pooledLocalCca(scored, o).mean, rho, 0.04) << "sequence, rho " << rho;
        o.fit = LocalCcaFit::kTrain;
        EXPECT_NEAR(pooledLocalCca(scored, o).mean, rho, 0.04) << "train, rho " << rho;
        // The per-window refit sees few independent samples of smooth motion: far above ρ.
        o.fit = LocalCcaFit::kWindow;
        EXPECT_GT(pooledLocalCca(scored, o).mean, rho + 0.2) << "window, rho " << rho;
    }
}

TEST(LocalCcaFit, TrainAppliesThePairOfTheTrainingSplitUnchanged) {
    // Training split: the relation is between x0 and y0; the scored split: between x1 and y1.
    const Eigen::Index n = 3000;
    Eigen::MatrixXd xt = smooth(3, n, 31), yt = smooth(3, n, 32);
    yt.row(0) = 0.8 * xt.row(0) + 0.6 * yt.row(0);
    Eigen::MatrixXd x = smooth(3, n, 33), y = smooth(3, n, 34);
    y.row(1) = 0.8 * x.row(1) + 0.6 * y.row(1);
    const std::vector<Stretch> training = {{&xt, &yt, nullptr}};
    const std::vector<Stretch> scored = {{&x, &y, nullptr, &training}};
    MetricOptions o;
    o.bootstrap = 1;
    o.fit = LocalCcaFit::kTrain;
    const LocalCcaSummary train = pooledLocalCca(scored, o);
    // By hand: the pair fitted on the training frames alone, each window's r of the projections.
    const LocalCcaPair pair = fitLocalCcaPair(xt, yt, {}, o);
    ASSERT_EQ(train.windowScores.size(), std::size_t(n / o.window));
    double sum = 0;
    for (Eigen::Index w = 0; w < n / o.window; ++w) {
        const Eigen::MatrixXd xw = x.middleCols(w * o.window, o.window), yw = y.middleCols(w * o.window, o.window);
        const double r = pearson(pair.xWeights.col(0).transpose() * xw, pair.yWeights.col(0).transpose() * yw);
        EXPECT_NEAR(train.windowScores[std::size_t(w)], r, 1e-12) << "window " << w;
        sum += r;
    }
    EXPECT_NEAR(train.mean, sum / double(n / o.window), 1e-12);
    // The scored split's own relation is in the other direction: fitted there it is found, from
    // the training split it is not.
    o.fit = LocalCcaFit::kSequence;
    EXPECT_GT(pooledLocalCca(scored, o).mean, 0.6);
    EXPECT_LT(std::abs(train.mean), 0.2);
    // Without a training split 'train' refuses, naming why.
    o.fit = LocalCcaFit::kTrain;
    const std::vector<Stretch> alone = {{&x, &y, nullptr}};
    EXPECT_NE(test::inputErrorOf([&] { pooledLocalCca(alone, o); }).find("'train' fits on the training split"), std::string::npos);
    // The chance of 'train' is out of sample too: unrelated shifted motion scores near 0.
    const ChanceDistribution c = pooledChance(scored, o);
    EXPECT_EQ(c.values.size(), std::size_t(o.shifts));
    EXPECT_LT(std::abs(c.mean), 0.15);
    // A training piece too short to shift stays out of the chance fits (the score still uses it).
    const Eigen::MatrixXd shortX = xt.leftCols(287), shortY = yt.leftCols(287);
    const std::vector<Stretch> withShort = {{&xt, &yt, nullptr}, {&shortX, &shortY, nullptr}};
    const std::vector<Stretch> scoredWithShort = {{&x, &y, nullptr, &withShort}};
    EXPECT_EQ(pooledChance(scoredWithShort, o).values, c.values);
    const std::vector<Stretch> onlyShort = {{&shortX, &shortY, nullptr}};
    const std::vector<Stretch> scoredOnlyShort = {{&x, &y, nullptr, &onlyShort}};
    EXPECT_NE(test::inputErrorOf([&] { pooledChance(scoredOnlyShort, o); }).find("at least two windows"), std::string::npos);
}

TEST(LocalCcaFit, UnknownDefinitionsAreRefused) {
    TempDir tmp;
    test::writeFile(tmp.file("fit.json"), R"({"metrics": {"local_cca": {"fit": "per-window"}}})");
    const auto config = test::runCli("experiment --take a.wav:b.bvh --config " + test::shellQuote(tmp.file("fit.json")) + " --out " +
                                     test::shellQuote(tmp.file("out")));
    EXPECT_EQ(config.exitCode, 2) << config.err;
    EXPECT_NE(config.err.find("fit.json:key metrics.local_cca.fit: unknown local CCA fit \"per-window\" (window, sequence or train)"),
              std::string::npos)
        << config.err;
    EXPECT_EQ(std::count(config.err.begin(), config.err.end(), '\n'), 1) << config.err;
    const auto option = test::runCli("experiment --take a.wav:b.bvh --local-cca-fit windowed --out " + test::shellQuote(tmp.file("out")));
    EXPECT_EQ(option.exitCode, 1) << option.err;
    EXPECT_NE(option.err.find("--local-cca-fit"), std::string::npos) << option.err;
    EXPECT_FALSE(test::fileExists(tmp.file("out")));
    EXPECT_EQ(test::inputErrorOf([] { parseLocalCcaFit("Window", "where"); }),
              "where: unknown local CCA fit 'Window' (window, sequence or train)");
}
