// The objective metrics: NMSE, SD, local CCA intervals, the chance distribution and the
// chance-corrected score, each checked against hand computations or statistical facts.
#include "headmotion/cca.h"
#include "headmotion/error.h"
#include "headmotion/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

using namespace headmotion;

namespace {

// White noise smoothed twice by a 25-frame moving average: correlated over ~0.3 s at 100 Hz,
// like head rotation, so per-window CCA is high by chance.
Eigen::MatrixXd smoothTrack(int dims, long frames, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, 1);
    const int w = 25;
    Eigen::MatrixXd noise(dims, frames + 2 * w);
    for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = n(rng);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(dims, frames + w);
    for (long t = 0; t < frames + w; ++t) a.col(t) = noise.middleCols(t, w).rowwise().mean();
    Eigen::MatrixXd b(dims, frames);
    for (long t = 0; t < frames; ++t) b.col(t) = a.middleCols(t, w).rowwise().mean();
    return b;
}

Eigen::MatrixXd whiteNoise(int dims, long frames, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, 1);
    Eigen::MatrixXd m(dims, frames);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
    return m;
}

}  // namespace

// ---- NMSE -----------------------------------------------------------------------------------

TEST(Nmse, PerfectPredictionIsZeroAndTheMeanIsOne) {
    const Eigen::MatrixXd truth = smoothTrack(3, 2000, 1) * 0.2;
    FrameMask mask(2000, 1);
    for (int t = 0; t < 2000; t += 3) mask[t] = 0;
    const Nmse perfect = nmse(truth, truth, mask);
    EXPECT_EQ(perfect.perAxis.size(), 3);
    EXPECT_DOUBLE_EQ(perfect.mean, 0.0);
    // The constant mean of the evaluated frames is the best constant: exactly 1 per axis.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    long n = 0;
    for (int t = 0; t < 2000; ++t)
        if (mask[t]) mean += truth.col(t), ++n;
    mean /= n;
    const Eigen::MatrixXd constant = mean.replicate(1, 2000);
    const Nmse c = nmse(constant, truth, mask);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(c.perAxis(d), 1.0, 1e-12);
    EXPECT_NEAR(c.mean, 1.0, 1e-12);
    EXPECT_EQ(c.frames, n);
}

TEST(Nmse, HandComputedCase) {
    Eigen::MatrixXd truth(3, 4), pred(3, 4);
    truth << 0, 1, 2, 3,  //
        1, 1, 3, 3,       //
        0, 2, 0, 2;
    pred << 0, 1, 2, 4,  //
        2, 2, 2, 2,      //
        0, 2, 0, 0;
    // rx: var 1.25, mse 0.25 → 0.2; ry: var 1, mse 1 → 1; rz: var 1, mse 1 → 1.
    const Nmse all = nmse(pred, truth);
    EXPECT_NEAR(all.perAxis(0), 0.2, 1e-15);
    EXPECT_NEAR(all.perAxis(1), 1.0, 1e-15);
    EXPECT_NEAR(all.perAxis(2), 1.0, 1e-15);
    EXPECT_NEAR(all.mean, 2.2 / 3, 1e-15);
    // Without frame 3: rx mse 0 → 0; ry var 8/9, mse 1 → 9/8; rz truth 0,2,0 var 8/9, mse 0.
    const Nmse masked = nmse(pred, truth, {1, 1, 1, 0});
    EXPECT_NEAR(masked.perAxis(0), 0.0, 1e-15);
    EXPECT_NEAR(masked.perAxis(1), 9.0 / 8, 1e-14);
    EXPECT_NEAR(masked.perAxis(2), 0.0, 1e-15);
    EXPECT_EQ(masked.frames, 3);
}

TEST(Nmse, BadInputNamesThePlace) {
    Eigen::MatrixXd truth = smoothTrack(3, 10, 2), pred = truth;
    pred(1, 7) = std::nan("");
    try {
        nmse(pred, truth);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("frame 7"), std::string::npos) << e.what();
    }
    FrameMask mask(10, 1);
    mask[7] = 0;  // a NaN in a frame that is not evaluated does not matter
    EXPECT_NEAR(nmse(pred, truth, mask).mean, 0.0, 1e-15);
    EXPECT_THROW(nmse(truth, truth, FrameMask(9, 1)), InputError);
    EXPECT_THROW(nmse(truth.leftCols(9), truth), InputError);
    EXPECT_THROW(nmse(truth, truth, FrameMask(10, 0)), InputError);
    // A constant truth axis has no variance: NaN there, not a huge number.
    Eigen::MatrixXd flat = truth;
    flat.row(2).setConstant(0.3);
    EXPECT_TRUE(std::isnan(nmse(truth, flat).perAxis(2)));
}

// ---- SD -------------------------------------------------------------------------------------

TEST(Sd, MatchesHandComputationAndRespectsTheMask) {
    Eigen::MatrixXd track(3, 5);
    track << 0, 1, 3, 6, 10,  //
        2, 2, 2, 2, 2,        //
        0, 1, 0, 1, 0;
    const MotionSd all = sd(track, {}, 100);
    EXPECT_NEAR(all.sd(0), std::sqrt(13.2), 1e-12);          // mean 4, squares 66 / 5
    EXPECT_NEAR(all.sdVelocity(0), std::sqrt(12500.0), 1e-9);  // 100,200,300,400 rad/s
    EXPECT_NEAR(all.sd(1), 0.0, 1e-15);
    EXPECT_NEAR(all.sdVelocity(1), 0.0, 1e-15);
    EXPECT_NEAR(all.sd(2), std::sqrt(0.24), 1e-12);  // 0,1,0,1,0: mean 0.4
    EXPECT_NEAR(all.sdVelocity(2), 100.0, 1e-9);      // ±100, mean 0
    EXPECT_EQ(all.velocityPairs, 4);
    // Frame 2 out: values 0,1,6,10; velocity only over the pairs (0,1) and (3,4): 100, 400.
    const MotionSd m = sd(track, {1, 1, 0, 1, 1}, 100);
    EXPECT_NEAR(m.sd(0), std::sqrt(16.1875), 1e-12);
    EXPECT_NEAR(m.sdVelocity(0), 150.0, 1e-9);
    EXPECT_EQ(m.frames, 4);
    EXPECT_EQ(m.velocityPairs, 2);
    // Velocity is per second: at 30 fps the same differences are 30/100 as fast.
    EXPECT_NEAR(sd(track, {}, 30).sdVelocity(0), std::sqrt(12500.0) * 0.3, 1e-9);
}

// ---- bootstrap ------------------------------------------------------------------------------

TEST(Bootstrap, IntervalContainsTheMeanShrinksAndIsSeeded) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.6, 0.1);
    std::vector<double> few, many;
    for (int i = 0; i < 10; ++i) few.push_back(n(rng));
    for (int i = 0; i < 400; ++i) many.push_back(n(rng));
    auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
    auto sdOf = [&](const std::vector<double>& v) {
        double m = mean(v), s = 0;
        for (double x : v) s += (x - m) * (x - m);
        return std::sqrt(s / v.size());
    };
    const Interval a = bootstrapInterval(few, 1000, 7), b = bootstrapInterval(many, 1000, 7);
    EXPECT_LT(a.low, mean(few));
    EXPECT_GT(a.high, mean(few));
    EXPECT_LT(b.low, mean(many));
    EXPECT_GT(b.high, mean(many));
    // 40x the windows: about sqrt(40) ≈ 6.3x narrower; and close to the normal theory width.
    EXPECT_LT(b.high - b.low, (a.high - a.low) / 3);
    const double theory = 2 * 1.96 * sdOf(many) / std::sqrt(400.0);
    EXPECT_NEAR(b.high - b.low, theory, 0.15 * theory);
    const Interval again = bootstrapInterval(many, 1000, 7);
    EXPECT_EQ(again.low, b.low);
    EXPECT_EQ(again.high, b.high);
    const Interval other = bootstrapInterval(many, 1000, 8);
    EXPECT_NE(other.low, b.low);
    EXPECT_EQ(bootstrapInterval({0.3}, 100, 1).low, 0.3);
    EXPECT_TRUE(std::isnan(bootstrapInterval({}, 100, 1).low));
}

TEST(LocalCcaSummary, SameSeedSameNumbersAndConsistentWithCca) {
    const Eigen::MatrixXd a = smoothTrack(3, 3000, 11), b = smoothTrack(3, 3000, 12);
    MetricOptions o;
    o.fit = LocalCcaFit::kWindow;  // the per-window refit (test_local_cca_fit.cpp: the others)
    const LocalCcaSummary s1 = localCcaSummary(a, b, {}, o), s2 = localCcaSummary(a, b, {}, o);
    EXPECT_EQ(s1.mean, s2.mean);
    EXPECT_EQ(s1.low, s2.low);
    EXPECT_EQ(s1.high, s2.high);
    EXPECT_EQ(s1.windowScores.size(), 10u);
    EXPECT_LE(s1.low, s1.mean);
    EXPECT_GE(s1.high, s1.mean);
    // Each window score is the first canonical correlation of that window (cca.h, same ridge).
    const CcaResult w3 = cca(a.middleCols(900, 300), b.middleCols(900, 300), 1, o.reg);
    EXPECT_NEAR(s1.windowScores[3], w3.correlations(0), 1e-9);
    EXPECT_EQ(s1.windowStarts[3], 900);
}

// ---- chance ---------------------------------------------------------------------------------

TEST(Chance, ShiftsNeverOverlapTheirWindows) {
    MetricOptions o;
    const long N = 1000;  // a 10 s test split at 100 Hz
    const std::vector<long> shifts = chanceShifts(N, o);
    ASSERT_EQ(shifts.size(), 20u);
    EXPECT_EQ(std::set<long>(shifts.begin(), shifts.end()).size(), 20u);  // distinct
    for (long s : shifts) {
        EXPECT_GE(s, o.window);
        EXPECT_LE(s, N - o.window);
        // Window [w, w+W) is paired with source frames [w−s, w−s+W) mod N: never the same time.
        for (long w = 0; w + o.window <= N; w += o.hop) {
            const long src = ((w - s) % N + N) % N;
            const long dist = std::min((src - w + N) % N, (w - src + N) % N);
            EXPECT_GE(dist, o.window) << "shift " << s << " window " << w;
        }
    }
    EXPECT_EQ(chanceShifts(N, o), shifts);  // seeded
    MetricOptions other = o;
    other.seed = 2;
    EXPECT_NE(chanceShifts(N, other), shifts);
    // Short tracks: every admissible shift, and none at all below two windows.
    EXPECT_EQ(chanceShifts(605, o), (std::vector<long>{300, 301, 302, 303, 304, 305}));
    EXPECT_THROW(chanceShifts(599, o), InputError);
    // circularShift: column t comes from t − s.
    Eigen::MatrixXd m(1, 5);
    m << 0, 1, 2, 3, 4;
    EXPECT_EQ(circularShift(m, 2), (Eigen::MatrixXd(1, 5) << 3, 4, 0, 1, 2).finished());
}

TEST(Chance, MeanMatchesIndependentTracksAndASystemNearTruthHasTheSmallestPValue) {
    for (LocalCcaFit fit : {LocalCcaFit::kWindow, LocalCcaFit::kSequence}) {
    SCOPED_TRACE(localCcaFitName(fit));
    MetricOptions o;
    o.fit = fit;
    const long N = 30000;  // 100 windows
    const Eigen::MatrixXd truth = smoothTrack(3, N, 21);
    const ChanceDistribution c = chanceDistribution(truth, {}, o);
    ASSERT_EQ(c.values.size(), 20u);
    // Local CCA of truth against independent smooth tracks of the same kind.
    double independent = 0;
    for (int k = 0; k < 4; ++k) independent += localCcaSummary(smoothTrack(3, N, 100 + k), truth, {}, o).mean / 4;
    if (fit == LocalCcaFit::kWindow) EXPECT_GT(c.mean, 0.3);  // high by chance: 3-d smooth signals in 300-frame windows
    EXPECT_NEAR(c.mean, independent, 0.03) << "chance " << c.mean << " independent " << independent;
    EXPECT_GE(c.p95, c.mean);
    EXPECT_LE(c.p95, *std::max_element(c.values.begin(), c.values.end()));
    // Truth plus a little noise beats every shift: p = 1 / (n + 1).
    const Eigen::MatrixXd system = truth + 0.05 * truth.cwiseAbs().maxCoeff() * whiteNoise(3, N, 22);
    const LocalCcaSummary s = localCcaSummary(system, truth, {}, o);
    EXPECT_GT(s.mean, 0.9);
    EXPECT_DOUBLE_EQ(pValue(c, s.mean), 1.0 / 21);
    // An independent system sits inside the chance distribution, p far from significant.
    EXPECT_GT(pValue(c, localCcaSummary(smoothTrack(3, N, 23), truth, {}, o).mean), 0.05);
    // Chance from another track works the same way and respects the mask.
    FrameMask mask(N, 1);
    for (long t = 0; t < N; t += 4) mask[t] = 0;
    const Eigen::MatrixXd other = smoothTrack(3, N, 24);
    const ChanceDistribution co = chanceDistribution(truth, mask, o, &other);
    EXPECT_NEAR(co.mean, independent, 0.04);
    const Eigen::MatrixXd shortTrack = Eigen::MatrixXd::Zero(3, 10);
    EXPECT_THROW(chanceDistribution(truth, {}, o, &shortTrack), InputError);
    }
}

// ---- chance-corrected score -----------------------------------------------------------------

TEST(ChanceCorrected, RemovesTheDimensionBiasOfAHundredDimensionalFeature) {
    MetricOptions o;
    o.fit = LocalCcaFit::kWindow;  // the bias is the per-window refit's
    const long N = 6000;  // 20 windows, a minute of speech
    const Eigen::MatrixXd motion = smoothTrack(3, N, 31);
    const Eigen::MatrixXd feature = whiteNoise(100, N, 32);  // independent of the motion
    const ChanceCorrected r = chanceCorrectedLocalCca(feature, motion, {}, o);
    EXPECT_GT(r.raw, 0.3) << "raw local CCA of noise should be inflated by dimension";
    EXPECT_LT(std::abs(r.corrected), 0.05) << "raw " << r.raw << " shifted " << r.shiftedMean;
    EXPECT_EQ(r.shifted.size(), 20u);
    // A feature that carries the motion (3 of its 100 dims) is clearly above its baseline.
    MetricOptions few = o;
    few.shifts = 5;  // enough for a clear difference, and keeps the test quick
    Eigen::MatrixXd informative = feature;
    informative.topRows(3) = motion / motion.cwiseAbs().maxCoeff() + 0.2 * whiteNoise(3, N, 33);
    const ChanceCorrected good = chanceCorrectedLocalCca(informative, motion, {}, few);
    EXPECT_GT(good.corrected, 0.1) << "raw " << good.raw << " shifted " << good.shiftedMean;
    // Float features give the same numbers as their double promotion.
    const Eigen::MatrixXf featureF = feature.leftCols(1200).cast<float>();
    const ChanceCorrected f = chanceCorrectedLocalCca(featureF, motion.leftCols(1200), {}, few);
    EXPECT_EQ(f.corrected,
              chanceCorrectedLocalCca(Eigen::MatrixXd(featureF.cast<double>()), motion.leftCols(1200), {}, few).corrected);
}

// ---- options --------------------------------------------------------------------------------

TEST(MetricOptions, DescribedAndValidated) {
    MetricOptions o;
    o.hop = 150;
    o.components = 2;
    const std::string text = describeOptions(o);
    for (const char* part : {"300 frames", "3 s", "every 150 frames", "overlapping", "first 2 canonical", "1000 resamples",
                             "20 circular shifts", "Random seed 1"})
        EXPECT_NE(text.find(part), std::string::npos) << part << " missing from: " << text;
    bool sawWindow = false;
    for (const auto& [k, v] : optionPairs(o)) sawWindow |= k == "window" && v == "300";
    EXPECT_TRUE(sawWindow);
    o.window = 1;
    try {
        validateOptions(o);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
    }
}
