// Metrics pooled over stretches window by window (pooled.h), against metrics.h's numbers.
#include <gtest/gtest.h>

#include <random>

#include "headmotion/metrics.h"
#include "headmotion/pooled.h"
#include "test_support.h"

using namespace headmotion;

namespace {

struct Tracks {
    Eigen::MatrixXd x, truth;
    FrameMask mask;
};

Tracks randomTracks(Eigen::Index n, unsigned seed, int xRows = 3) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    Tracks t;
    t.truth.resize(3, n);
    t.x.resize(xRows, n);
    // Smooth motion, and an x that partly follows it.
    Eigen::Vector3d state = Eigen::Vector3d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) state(a) = 0.97 * state(a) + 0.1 * g(rng);
        t.truth.col(i) = state;
        for (int r = 0; r < xRows; ++r) t.x(r, i) = 0.5 * state(r % 3) + g(rng) * 0.2;
    }
    t.mask.assign(std::size_t(n), 1);
    for (Eigen::Index i = 0; i < n; ++i)
        if ((i / 70) % 5 == 4) t.mask[std::size_t(i)] = 0;  // pauses
    return t;
}

}  // namespace

// Windows are laid in each stretch on its own; the chance value of a draw pools every window of
// every stretch, each under its own shift; with one stretch everything is metrics.h's number.
TEST(Pooled, WindowsStayInsideTheirStretchAndChancePoolsWindowByWindow) {
    MetricOptions o;
    o.bootstrap = 300;
    o.shifts = 12;
    const Tracks a = randomTracks(950, 1), b = randomTracks(1400, 2);
    const std::vector<Stretch> both = {{&a.x, &a.truth, &a.mask}, {&b.x, &b.truth, &b.mask}};
    const LocalCcaSummary la = localCcaSummary(a.x, a.truth, a.mask, o), lb = localCcaSummary(b.x, b.truth, b.mask, o);
    const LocalCcaSummary p = pooledLocalCca(both, o);
    std::vector<double> expect = la.windowScores;
    expect.insert(expect.end(), lb.windowScores.begin(), lb.windowScores.end());
    ASSERT_EQ(p.windowScores.size(), expect.size());
    EXPECT_EQ(p.windowScores.size(), 3u + 4u) << "950 frames hold 3 windows of 300, 1400 hold 4; none straddles";
    for (std::size_t i = 0; i < expect.size(); ++i) EXPECT_DOUBLE_EQ(p.windowScores[i], expect[i]);
    EXPECT_EQ(p.windowStarts.back(), 950 + lb.windowStarts.back()) << "starts are in the stretches laid end to end";
    double sum = 0;
    for (double v : expect) sum += v;
    EXPECT_NEAR(p.mean, sum / double(expect.size()), 1e-12);
    const Interval iv = bootstrapInterval(expect, o.bootstrap, o.seed);
    EXPECT_DOUBLE_EQ(p.low, iv.low);
    EXPECT_DOUBLE_EQ(p.high, iv.high);

    // Chance: draw i = (windows of a × a's value at its i-th shift + the same for b) / all windows.
    const ChanceDistribution ca = chanceDistribution(a.truth, a.mask, o), cb = chanceDistribution(b.truth, b.mask, o);
    const ChanceDistribution pc = pooledChance(both, o);
    ASSERT_EQ(pc.values.size(), std::size_t(o.shifts));
    const double na = double(localCcaSummary(a.truth, a.truth, a.mask, o).windowScores.size());
    const double nb = double(localCcaSummary(b.truth, b.truth, b.mask, o).windowScores.size());
    for (std::size_t i = 0; i < pc.values.size(); ++i)
        EXPECT_NEAR(pc.values[i], (na * ca.values[i] + nb * cb.values[i]) / (na + nb), 1e-12) << "draw " << i;
    EXPECT_EQ(pc.shifts, ca.shifts);

    // One stretch: the numbers of metrics.h.
    const std::vector<Stretch> one = {{&a.x, &a.truth, &a.mask}};
    const ChanceDistribution p1 = pooledChance(one, o);
    for (std::size_t i = 0; i < p1.values.size(); ++i) EXPECT_NEAR(p1.values[i], ca.values[i], 1e-12);
    EXPECT_NEAR(p1.p95, ca.p95, 1e-12);
    const PredictionScore s1 = pooledScore(one, o), s = scorePrediction(a.x, a.truth, a.mask, o);
    EXPECT_DOUBLE_EQ(s1.nmse, s.nmse);
    EXPECT_DOUBLE_EQ(s1.globalCca, s.globalCca);
    EXPECT_NEAR(s1.localCca, s.localCca, 1e-12);
    EXPECT_DOUBLE_EQ(s1.low, s.low);
    EXPECT_EQ(s1.windows, s.windows);
    const Tracks f = randomTracks(950, 1, 8);
    const std::vector<Stretch> feat = {{&f.x, &f.truth, &f.mask}};
    const ChanceCorrected c1 = pooledChanceCorrected(feat, o), c = chanceCorrectedLocalCca(f.x, f.truth, f.mask, o);
    EXPECT_NEAR(c1.corrected, c.corrected, 1e-12);
    EXPECT_NEAR(c1.shiftedMean, c.shiftedMean, 1e-12);
    // A stretch shorter than two windows has no chance distribution.
    const Tracks s5 = randomTracks(500, 3);
    const std::vector<Stretch> bad = {{&a.x, &a.truth, &a.mask}, {&s5.x, &s5.truth, &s5.mask}};
    EXPECT_NE(test::inputErrorOf([&] { pooledChance(bad, o); }).find("fewer than two windows"), std::string::npos);
}

