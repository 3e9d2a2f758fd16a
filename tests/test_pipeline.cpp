// The pipeline's one scorer (pipeline.h): with one stretch exactly metrics.h's numbers; with
// several, windows inside each stretch, never across a take or fold boundary, for every split kind.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "headmotion/metrics.h"
#include "headmotion/pipeline.h"
#include "headmotion/pooled.h"

using namespace headmotion;

namespace {

// Smooth motion of its own seed (two seeds: unrelated motions, a jump where they meet) and a
// prediction that partly follows it.
ScoredStretch stretch(int split, int take, int fold, Eigen::Index start, Eigen::Index n, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    ScoredStretch s;
    s.split = split;
    s.take = take;
    s.fold = fold;
    s.start = start;
    s.truth.resize(3, n);
    Eigen::MatrixXd pred(3, n);
    Eigen::Vector3d state = Eigen::Vector3d::Constant(seed % 2 ? 0.4 : -0.4);
    for (Eigen::Index i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) state(a) = 0.97 * state(a) + 0.1 * g(rng);
        s.truth.col(i) = state;
        for (int a = 0; a < 3; ++a) pred(a, i) = 0.6 * state(a) + 0.2 * g(rng);
    }
    s.speaking.assign(std::size_t(n), 1);
    for (Eigen::Index i = 0; i < n; ++i)
        if ((i / 70) % 5 == 4) s.speaking[std::size_t(i)] = 0;
    s.predictions.emplace_back("mfcc", pred);
    return s;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

MetricOptions options() {
    MetricOptions o;
    o.bootstrap = 200;
    o.shifts = 8;
    return o;
}

const Table2Row& row(const ExperimentResults& r, const std::string& split, int take = -1) {
    for (const Table2Row& x : r.table2)
        if (x.split == split && x.take == take) return x;
    throw std::runtime_error("no table2 row " + split);
}

// The scorer's pooled row over `stretches` is the mean over each stretch's own windows (the
// windows of localCcaSummary on that stretch alone), and the curve's windows never span the
// boundary between two stretches laid end to end.
void expectPooledByWindows(const std::vector<ScoredStretch>& all, const ExperimentResults& res, const std::string& split, int role) {
    const MetricOptions o = options();
    std::vector<double> windows;
    std::vector<Eigen::Index> bounds = {0};
    for (const ScoredStretch& s : all) {
        if (s.split != role) continue;
        const LocalCcaSummary own = localCcaSummary(s.prediction("mfcc"), s.truth, s.speaking, o);
        windows.insert(windows.end(), own.windowScores.begin(), own.windowScores.end());
        bounds.push_back(bounds.back() + s.frames());
    }
    ASSERT_GT(bounds.size(), 2u) << "the split holds several stretches";
    double sum = 0;
    for (double w : windows) sum += w;
    const Table2Row& r = row(res, split);
    EXPECT_EQ(r.windows, int(windows.size()));
    EXPECT_NEAR(r.localCca, sum / double(windows.size()), 1e-12);
    // Laid end to end, the split's windows would straddle the boundary and score otherwise.
    Eigen::MatrixXd x(3, bounds.back()), y(3, bounds.back());
    FrameMask m;
    Eigen::Index j = 0;
    for (const ScoredStretch& s : all)
        if (s.split == role) {
            x.middleCols(j, s.frames()) = s.prediction("mfcc");
            y.middleCols(j, s.frames()) = s.truth;
            m.insert(m.end(), s.speaking.begin(), s.speaking.end());
            j += s.frames();
        }
    EXPECT_NE(r.localCca, localCcaSummary(x, y, m, o).mean) << "a window across the boundary would change the score";
    if (role != kTest) return;
    for (const LocalCcaCurve& c : res.curves)
        for (double centre : c.seconds) {
            const double first = centre * o.frameRate - 0.5 * o.window, last = first + o.window;
            bool inside = false;
            for (std::size_t b = 0; b + 1 < bounds.size(); ++b) inside |= first >= double(bounds[b]) && last <= double(bounds[b + 1]);
            EXPECT_TRUE(inside) << "window [" << first << ", " << last << ") spans a boundary";
        }
}

ExperimentResults score(const std::vector<ScoredStretch>& s, const ScoreBlocks& blocks) {
    ExperimentResults r;
    ScoreOptions o;
    o.metrics = options();
    scoreTables(s, blocks, {"mfcc"}, o, r, [](const std::string&) {});
    return r;
}

}  // namespace

// One stretch: every pooled function returns metrics.h's number, to the bit.
TEST(Pipeline, OneStretchScoresExactlyAsMetricsH) {
    const MetricOptions o = options();
    const ScoredStretch s = stretch(kTest, 0, 0, 0, 1250, 1);
    const Eigen::MatrixXd& x = s.prediction("mfcc");
    const std::vector<Stretch> one = {{&x, &s.truth, &s.speaking}};
    const PredictionScore p = pooledScore(one, o), q = scorePrediction(x, s.truth, s.speaking, o);
    for (auto [a, b] : {std::pair{p.nmse, q.nmse}, {p.localCca, q.localCca}, {p.low, q.low}, {p.high, q.high}, {p.globalCca, q.globalCca}})
        EXPECT_TRUE(sameBits(a, b)) << a << " vs " << b;
    EXPECT_EQ(p.local.windowScores, q.local.windowScores);
    const ChanceDistribution c = pooledChance(one, o), d = chanceDistribution(s.truth, s.speaking, o);
    EXPECT_EQ(c.values, d.values);
    EXPECT_EQ(c.shifts, d.shifts);
    EXPECT_TRUE(sameBits(c.mean, d.mean) && sameBits(c.p95, d.p95));
    const ChanceCorrected e = pooledChanceCorrected(one, o), f = chanceCorrectedLocalCca(x, s.truth, s.speaking, o);
    EXPECT_TRUE(sameBits(e.corrected, f.corrected) && sameBits(e.shiftedMean, f.shiftedMean));
    const MotionSd g = pooledSd(one, o.frameRate), h = sd(x, s.speaking, o.frameRate);
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(sameBits(g.sd(a), h.sd(a)) && sameBits(g.sdVelocity(a), h.sdVelocity(a)));

    // The whole scorer on a one-stretch split: Table 2's row and its p-value are metrics.h's.
    const ExperimentResults r = score({s}, splitBlocks({s}));
    ASSERT_EQ(r.table2.size(), 1u);
    EXPECT_TRUE(sameBits(r.table2[0].localCca, q.localCca) && sameBits(r.table2[0].nmse, q.nmse));
    EXPECT_TRUE(sameBits(r.table2[0].pValue, pValue(d, q.localCca)));
    ASSERT_EQ(r.chance.size(), 1u);
    EXPECT_EQ(r.chance[0].shifts, d.shifts);
}

// A takes split: the test split holds two whole takes whose motions are unrelated where they meet.
TEST(Pipeline, TakesSplitPoolsEachTakesOwnWindows) {
    const std::vector<ScoredStretch> s = {stretch(kTrain, 0, 0, 0, 1300, 5), stretch(kTest, 1, 0, 0, 950, 1), stretch(kTest, 2, 0, 0, 1400, 2)};
    const ExperimentResults r = score(s, splitBlocks(s));
    expectPooledByWindows(s, r, "test", kTest);
    // Each take's own row is that take scored alone.
    const PredictionScore one = scorePrediction(s[2].prediction("mfcc"), s[2].truth, s[2].speaking, options());
    EXPECT_TRUE(sameBits(row(r, "test", 2).localCca, one.localCca));
    // The SD's velocity pairs stay inside a take: the jump between the takes is not a velocity.
    Eigen::MatrixXd both(3, 950 + 1400);
    both << s[1].truth, s[2].truth;
    FrameMask m = s[1].speaking;
    m.insert(m.end(), s[2].speaking.begin(), s[2].speaking.end());
    ASSERT_TRUE(m[949] && m[950]);
    const MotionSd laidEndToEnd = sd(both, m, 100), pooled = pooledSd(stretchesOf(s, {"test", kTest}, ""), 100);
    EXPECT_EQ(pooled.velocityPairs, laidEndToEnd.velocityPairs - 1) << "no pair across the boundary";
    EXPECT_NEAR(pooled.sd(0), laidEndToEnd.sd(0), 1e-12);
    EXPECT_DOUBLE_EQ(r.sd[0].sdVelocity, pooled.sdVelocity(0));
}

// A time split: each take cut in time gives one piece per take in every split.
TEST(Pipeline, TimeSplitPoolsOnePiecePerTakePerSplit) {
    std::vector<ScoredStretch> s;
    for (int take = 0; take < 2; ++take) {
        s.push_back(stretch(kTrain, take, 0, 0, 1400, 10 + unsigned(take)));
        s.push_back(stretch(kValid, take, 0, 1400, 300, 20 + unsigned(take)));
        s.push_back(stretch(kTest, take, 0, 1700, 950 + 300 * take, 30 + unsigned(take)));
    }
    const ExperimentResults r = score(s, splitBlocks(s));
    expectPooledByWindows(s, r, "train", kTrain);
    expectPooledByWindows(s, r, "test", kTest);
    ASSERT_EQ(r.chance.size(), 3u) << "a chance row per split, once";
    EXPECT_TRUE(std::isnan(r.chance[1].mean)) << "valid's 300-frame pieces are too short for shifts: NaN, said in the log";
    EXPECT_EQ(r.chance[0].shifts.front(), 0) << "several stretches: the draw number";
    EXPECT_TRUE(std::isfinite(row(r, "test").pValue));
}

// k-fold: the pooled test split is the folds' stretches; a fold's row is its own stretches.
TEST(Pipeline, KfoldPoolsTheFoldsWindowByWindow) {
    const std::vector<ScoredStretch> s = {stretch(kTest, 0, 1, 0, 950, 1), stretch(kTest, 0, 2, 950, 950, 2),
                                          stretch(kTest, 1, 1, 0, 1250, 3), stretch(kTest, 1, 2, 1250, 1250, 4)};
    const ExperimentResults r = score(s, foldBlocks(s, 2));
    expectPooledByWindows(s, r, "test", kTest);
    std::vector<double> fold2;
    for (const ScoredStretch& x : s)
        if (x.fold == 2)
            for (double w : localCcaSummary(x.prediction("mfcc"), x.truth, x.speaking, options()).windowScores) fold2.push_back(w);
    double sum = 0;
    for (double w : fold2) sum += w;
    EXPECT_NEAR(row(r, "fold2").localCca, sum / double(fold2.size()), 1e-12);
    EXPECT_EQ(row(r, "fold1").windows + row(r, "fold2").windows, row(r, "test").windows);
}
