// Speech features against SPTK 3.9 (the `sptk` binaries) on the real take, plus the properties
// the rest of the pipeline relies on: frame convention, delta edges, F0 on known tones,
// normalisation statistics from a chosen subset, names and shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {

void writeRawFloats(const std::string& path, const std::vector<float>& v) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
}

std::vector<float> readRawFloats(const std::string& path) {
    const std::string bytes = readFile(path);
    std::vector<float> v(bytes.size() / sizeof(float));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
    return v;
}

// Runs a shell pipeline and fails the test with its stderr if it does not exit 0.
void runOrFail(const std::string& commandLine) {
    const CommandResult r = run(commandLine);
    ASSERT_EQ(r.exitCode, 0) << commandLine << "\n" << r.err;
}

bool haveSptk() { return run("command -v sptk").exitCode == 0; }

// Frames x dims file (what sptk writes) -> dims x frames matrix.
Eigen::MatrixXf asColumns(const std::vector<float>& v, int dims) {
    return Eigen::Map<const Eigen::MatrixXf>(v.data(), dims, Eigen::Index(v.size()) / dims);
}

// Counts entries that differ by more than 1e-3 relative (1e-3 absolute near 0).
long countMismatches(const Eigen::MatrixXf& ours, const Eigen::MatrixXf& ref, std::string* first) {
    long bad = 0;
    for (Eigen::Index t = 0; t < ref.cols(); ++t)
        for (Eigen::Index d = 0; d < ref.rows(); ++d) {
            const double a = ours(d, t), b = ref(d, t);
            if (std::abs(a - b) > 1e-3 * std::max(1.0, std::abs(b))) {
                if (bad++ == 0 && first)
                    *first = "dim " + std::to_string(d) + " frame " + std::to_string(t) + ": ours " +
                             std::to_string(a) + " sptk " + std::to_string(b);
            }
        }
    return bad;
}

const Signal& realTake() {
    static const Signal s = [] {
        const std::string wav = realTakeWav();
        return wav.empty() ? Signal{} : loadSpeech(wav).analysis;
    }();
    return s;
}

Signal signal4k(std::vector<float> samples) {
    Signal s;
    s.rate = 4000;
    s.channels = 1;
    s.samples = std::move(samples);
    return s;
}

// A voiced-like tone: harmonics 1..5 of f0 with falling amplitude.
Signal harmonicTone(double f0, double seconds, double amplitude = 0.3) {
    std::vector<float> x(std::size_t(seconds * 4000));
    for (std::size_t i = 0; i < x.size(); ++i) {
        double v = 0;
        for (int h = 1; h <= 5 && h * f0 < 1900; ++h) v += std::sin(2 * M_PI * h * f0 * double(i) / 4000) / h;
        x[i] = float(amplitude * v / 2);
    }
    return signal4k(std::move(x));
}

}  // namespace

TEST(Features, FramesAreSptkFrameColumnsAndCountIsCeil) {
    ASSERT_TRUE(haveSptk()) << "sptk (Debian package sptk) is needed for the reference checks";
    TempDir dir;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    for (std::size_t n : {1u, 39u, 40u, 41u, 99u, 100u, 1001u}) {
        std::vector<float> x(n);
        for (float& v : x) v = u(rng);
        writeRawFloats(dir.file("x.f32"), x);
        runOrFail("sptk frame -l 100 -p 40 " + shellQuote(dir.file("x.f32")) + " > " + shellQuote(dir.file("f.f32")));
        const Eigen::MatrixXf ref = asColumns(readRawFloats(dir.file("f.f32")), 100);
        const Eigen::MatrixXf ours = waveformFrames(signal4k(x));
        EXPECT_EQ(frameCount(n), ref.cols()) << n << " samples";
        ASSERT_EQ(ours.rows(), 100);
        ASSERT_EQ(ours.cols(), ref.cols()) << n << " samples";
        EXPECT_EQ((ours - ref).cwiseAbs().maxCoeff(), 0.0f) << n << " samples";
    }
    EXPECT_EQ(frameCount(0), 0);
    EXPECT_EQ(waveformFrames(signal4k({})).cols(), 0);
}

// The CCCAE's companded input against SPTK's `ulaw` (-v 1: samples in [-1, 1]).
TEST(Features, MuLawMatchesSptkUlaw) {
    ASSERT_TRUE(haveSptk()) << "sptk (Debian package sptk) is needed for the reference checks";
    TempDir dir;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> x(400);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = i < 100 ? u(rng) * 1e-3f : u(rng);  // quiet and loud
    x[0] = 0.0f;
    x[1] = 1.0f;
    x[2] = -1.0f;
    writeRawFloats(dir.file("x.f32"), x);
    runOrFail("sptk ulaw -v 1 -u 255 " + shellQuote(dir.file("x.f32")) + " > " + shellQuote(dir.file("y.f32")));
    const Eigen::MatrixXf ref = asColumns(readRawFloats(dir.file("y.f32")), 100);
    const Eigen::MatrixXf ours = muLaw(asColumns(x, 100), 255.0);
    ASSERT_EQ(ours.cols(), ref.cols());
    EXPECT_LT((ours - ref).cwiseAbs().maxCoeff(), 1e-6f);
    const Eigen::MatrixXf same = asColumns(x, 100);
    EXPECT_EQ(muLaw(same, 0.0), same);                                      // mu 0: linear
    EXPECT_EQ(muLaw(Eigen::MatrixXf::Constant(1, 1, 3.0f), 255.0)(0, 0), 1.0f);  // clamped to [-1, 1]
    EXPECT_THROW(muLaw(same, -1.0), std::invalid_argument);
}

TEST(Features, MfccMatchesSptkOnRealTake) {
    if (realTake().samples.empty()) GTEST_SKIP() << "../shared real take not present";
    ASSERT_TRUE(haveSptk()) << "sptk (Debian package sptk) is needed for the reference checks";
    TempDir dir;
    const Signal& s = realTake();
    // Our loadSpeech output, byte for byte, is what SPTK sees; sopr scales it to 16-bit units
    // (x 32768 is exact in float) as SPTK's -e floor of 1 expects. mfcc applies its own Hamming
    // window, so there is no `sptk window` stage.
    writeRawFloats(dir.file("x.f32"), s.samples);
    const std::string q = shellQuote(dir.path());
    runOrFail("cd " + q +
              " && sptk sopr -m 32768 x.f32 | sptk frame -l 100 -p 40"
              " | sptk mfcc -l 100 -L 128 -s 4 -m 12 -n 20 -a 0.97 -c 22 -e 1 -w 0 -E > ref13.f32"
              " && sptk delta -m 12 -d -0.5 0 0.5 -d 1 -2 1 ref13.f32 > ref39.f32");
    const Eigen::MatrixXf ref = asColumns(readRawFloats(dir.file("ref39.f32")), 39);
    ASSERT_EQ(ref.cols(), frameCount(s.samples.size()));

    MfccConfig exact;
    exact.energyFloor = 0.0;  // SPTK's own -1e10 for all-zero frames
    const Eigen::MatrixXf ours = mfcc39(s, exact);
    ASSERT_EQ(ours.rows(), 39);
    ASSERT_EQ(ours.cols(), ref.cols());
    std::string first;
    EXPECT_EQ(countMismatches(ours.topRows(13), ref.topRows(13), &first), 0) << "statics: " << first;
    EXPECT_EQ(countMismatches(ours.middleRows(13, 13), ref.middleRows(13, 13), &first), 0) << "delta: " << first;
    EXPECT_EQ(countMismatches(ours.bottomRows(13), ref.bottomRows(13), &first), 0) << "delta-delta: " << first;
    const double maxDiff = (ours.topRows(12) - ref.topRows(12)).cwiseAbs().maxCoeff();
    std::printf("mfcc vs sptk: %lld frames, max |diff| of c1..c12 = %.3g\n", (long long)ref.cols(), maxDiff);

    // The default floors the energy at log(1) = 0 and otherwise equals SPTK.
    const Eigen::MatrixXf dflt = mfccStatic(s);
    int floored = 0;
    for (Eigen::Index t = 0; t < ref.cols(); ++t) {
        const float e = std::max(ref(12, t), 0.0f);
        floored += ref(12, t) < 0;
        ASSERT_NEAR(dflt(12, t), e, 1e-3 * std::max(1.0f, std::abs(e))) << "frame " << t;
    }
    EXPECT_GT(floored, 0) << "the take starts with digital silence, where SPTK writes -1e10";
    EXPECT_EQ((dflt.topRows(12) - ours.topRows(12)).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Features, FbankUsesSptkFilterbankWith26Channels) {
    if (realTake().samples.empty()) GTEST_SKIP() << "../shared real take not present";
    ASSERT_TRUE(haveSptk());
    TempDir dir;
    const Signal& s = realTake();
    writeRawFloats(dir.file("x.f32"), s.samples);
    runOrFail("cd " + shellQuote(dir.path()) +
              " && sptk sopr -m 32768 x.f32 | sptk frame -l 100 -p 40 | sptk mfcc -l 100 -s 4 -n 26 -E > ref.f32");
    const Eigen::MatrixXf ref = asColumns(readRawFloats(dir.file("ref.f32")), 13);
    MfccConfig c26;
    c26.channels = 26;
    c26.energyFloor = 0.0;
    std::string first;
    EXPECT_EQ(countMismatches(mfccStatic(s, c26), ref, &first), 0) << first;

    // fbank27's channels are the log filterbank SPTK's cepstra come from: its DCT-II + lifter
    // reproduces `sptk mfcc -n 26`, and its last row is the (floored) energy.
    const Eigen::MatrixXf fb = fbank27(s);
    ASSERT_EQ(fb.rows(), 27);
    ASSERT_EQ(fb.cols(), ref.cols());
    Eigen::MatrixXf dct(12, 26);
    for (int k = 1; k <= 12; ++k)
        for (int i = 0; i < 26; ++i)
            dct(k - 1, i) = float((1 + 11 * std::sin(M_PI * k / 22)) * std::sqrt(2.0 / 26) * std::cos(M_PI * k * (i + 0.5) / 26));
    const Eigen::MatrixXf cep = dct * fb.topRows(26);
    EXPECT_EQ(countMismatches(cep, ref.topRows(12), &first), 0) << first;
    for (Eigen::Index t = 0; t < ref.cols(); ++t)
        ASSERT_NEAR(fb(26, t), std::max(ref(12, t), 0.0f), 1e-3 * std::max(1.0f, std::abs(ref(12, t)))) << t;
    EXPECT_GE(fb.topRows(26).minCoeff(), 0.0f);  // log(max(x, 1))
}

TEST(Features, DeltasReplicateEdgeFramesLikeSptkDelta) {
    // x = 1 2 4 8 16 32 with the edge frame repeated outside: the definition, by hand.
    Eigen::MatrixXf x(1, 6);
    x << 1, 2, 4, 8, 16, 32;
    const Eigen::MatrixXf d = deltas(x);
    ASSERT_EQ(d.rows(), 2);
    Eigen::MatrixXf expected(2, 6);
    expected << 0.5, 1.5, 3, 6, 12, 8,  // 0.5 (x[t+1] - x[t-1]); ends: (2-1)/2, (32-16)/2
        1, 1, 2, 4, 8, -16;             // x[t-1] - 2x[t] + x[t+1]; ends: 1-2+2, 16-64+32
    EXPECT_EQ((d - expected).cwiseAbs().maxCoeff(), 0.0f);

    // A 5-tap window and a single frame reach past both edges.
    const Eigen::MatrixXf d5 = deltas(x, {{0.25, 0, -0.5, 0, 0.25}});
    EXPECT_FLOAT_EQ(d5(0, 0), 0.25f * 1 - 0.5f * 1 + 0.25f * 4);
    EXPECT_FLOAT_EQ(d5(0, 5), 0.25f * 8 - 0.5f * 32 + 0.25f * 32);
    Eigen::MatrixXf one(2, 1);
    one << 3, -1;
    EXPECT_EQ(deltas(one).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_EQ(deltas(Eigen::MatrixXf(3, 0)).cols(), 0);
    EXPECT_THROW(deltas(x, {{1, -1}}), std::invalid_argument);

    // And against the binary on random 3-d data.
    ASSERT_TRUE(haveSptk());
    TempDir dir;
    std::mt19937 rng(3);
    std::normal_distribution<float> g;
    Eigen::MatrixXf r(3, 50);
    for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = g(rng);
    writeRawFloats(dir.file("r.f32"), std::vector<float>(r.data(), r.data() + r.size()));
    runOrFail("sptk delta -m 2 -d -0.5 0 0.5 -d 1 -2 1 " + shellQuote(dir.file("r.f32")) + " > " +
              shellQuote(dir.file("d.f32")));
    const Eigen::MatrixXf ref = asColumns(readRawFloats(dir.file("d.f32")), 9);
    ASSERT_EQ(ref.cols(), 50);
    EXPECT_LT((ref.bottomRows(6) - deltas(r)).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_EQ((ref.topRows(3) - r).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Features, F0AgreesWithSptkRaptOnRealTake) {
    if (realTake().samples.empty()) GTEST_SKIP() << "../shared real take not present";
    ASSERT_TRUE(haveSptk());
    TempDir dir;
    const Signal& s = realTake();
    writeRawFloats(dir.file("x.f32"), s.samples);
    // Female speaker, expressive: 80..500 Hz for both (with -H 400 RAPT halves the many
    // 370-400 Hz stretches that its own SWIPE' and our NCCF agree on).
    runOrFail("cd " + shellQuote(dir.path()) +
              " && sptk sopr -m 32768 x.f32 | sptk pitch -a 0 -s 4 -p 40 -L 80 -H 500 -o 1 > rapt.f32");
    const std::vector<float> rapt = readRawFloats(dir.file("rapt.f32"));
    F0Config c;
    c.minF0 = 80;
    c.maxF0 = 500;
    const F0Track ours = trackF0(s, c);
    ASSERT_EQ(ours.f0.size(), std::size_t(frameCount(s.samples.size())));
    ASSERT_EQ(ours.voicing.size(), ours.f0.size());
    ASSERT_EQ(rapt.size(), ours.f0.size());
    // RAPT's frame t analyses the span that STARTS at sample t*40 (7.5 ms window + the longest
    // lag, ~80 samples), so its centre is one frame later than ours: compare rapt[t] with
    // ours[t+1].
    long both = 0, close = 0, same = 0, n = 0;
    for (std::size_t t = 0; t + 1 < rapt.size(); ++t) {
        const float a = rapt[t], b = ours.f0[t + 1];
        ++n;
        same += (a > 0) == (b > 0);
        if (a > 0 && b > 0) {
            ++both;
            close += std::abs(b - a) <= 0.05f * a;
        }
    }
    const double f0Agree = double(close) / double(both), vuAgree = double(same) / double(n);
    std::printf("F0 vs sptk pitch (RAPT): %ld frames voiced in both, %.1f %% within 5 %%; voicing agrees on %.1f %% of %ld frames\n",
                both, 100 * f0Agree, 100 * vuAgree, n);
    EXPECT_GT(both, n / 4);
    EXPECT_GE(f0Agree, 0.90);
    EXPECT_GE(vuAgree, 0.85);
    for (float v : ours.voicing) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
}

TEST(Features, F0OfTonesAndSilence) {
    for (double hz : {100.0, 180.0, 260.0, 380.0}) {
        const F0Track tr = trackF0(harmonicTone(hz, 1.0));
        ASSERT_EQ(tr.f0.size(), 100u);
        for (int t = 5; t < 95; ++t) {
            EXPECT_NEAR(tr.f0[std::size_t(t)], hz, 0.01 * hz) << hz << " Hz, frame " << t;
            EXPECT_GT(tr.voicing[std::size_t(t)], 0.9f);
        }
    }
    // Tone, then silence (plus faint noise): the silence is unvoiced.
    Signal s = harmonicTone(200, 1.0);
    std::mt19937 rng(1);
    std::normal_distribution<float> g(0, 1e-4f);
    for (int i = 0; i < 4000; ++i) s.samples.push_back(g(rng));
    const F0Track tr = trackF0(s);
    for (int t = 110; t < 195; ++t) EXPECT_EQ(tr.f0[std::size_t(t)], 0.0f) << t;
    EXPECT_TRUE(trackF0(signal4k({})).f0.empty());
}

TEST(Features, F0eIsSmoothedLogF0AndEnergyWithDeltas) {
    // 150 Hz then 300 Hz, with a silent gap: lf0 steps from ln 150 to ln 300 and is
    // interpolated across the gap; the moving average spreads the step over ~10 frames.
    Signal s = harmonicTone(150, 1.0);
    s.samples.resize(6000, 0.0f);
    const Signal b = harmonicTone(300, 1.0);
    s.samples.insert(s.samples.end(), b.samples.begin(), b.samples.end());
    const Eigen::MatrixXf f = f0e6(s);
    ASSERT_EQ(f.rows(), 6);
    ASSERT_EQ(f.cols(), 250);
    EXPECT_EQ(featureNames(FeatureSet::F0e).size(), 6u);
    EXPECT_NEAR(f(0, 50), std::log(150.0), 0.01);
    EXPECT_NEAR(f(0, 200), std::log(300.0), 0.01);
    for (int t = 105; t < 145; ++t) {  // in the gap: between the two, rising
        EXPECT_GT(f(0, t), std::log(150.0));
        EXPECT_LT(f(0, t), std::log(300.0));
        EXPECT_GT(f(2, t), 0.0f);
    }
    EXPECT_NEAR(f(2, 50), 0.0, 1e-4);  // steady: delta ~ 0
    // Energy: the silent gap is ~0 (log of the floor), the tones well above; smoothing makes
    // the edge gradual: frame 100 (half silent window) lies between.
    EXPECT_GT(f(1, 50), 15.0f);
    EXPECT_NEAR(f(1, 125), 0.0f, 1e-3);
    EXPECT_LT(f(1, 100), f(1, 50));
    EXPECT_GT(f(1, 100), f(1, 125));
    for (Eigen::Index i = 0; i < f.size(); ++i) ASSERT_TRUE(std::isfinite(f.data()[i]));
}

TEST(Features, NormaliserUsesOnlyTheChosenFrames) {
    // Chosen frames ~ N(5, 2^2) in dim 0; the others are far off (~100, sd 50). Dim 1 is
    // constant on the chosen frames but not elsewhere.
    std::mt19937 rng(11);
    std::normal_distribution<float> chosen(5, 2), other(100, 50);
    const int frames = 4000;
    Eigen::MatrixXf x(2, frames);
    std::vector<uint8_t> use(frames);
    for (int t = 0; t < frames; ++t) {
        use[std::size_t(t)] = t % 3 == 0;
        x(0, t) = use[std::size_t(t)] ? chosen(rng) : other(rng);
        x(1, t) = use[std::size_t(t)] ? 7.0f : other(rng);
    }
    // Reference statistics straight from the chosen columns.
    double sum = 0, sq = 0;
    int count = 0;
    for (int t = 0; t < frames; ++t)
        if (use[std::size_t(t)]) {
            sum += x(0, t);
            ++count;
        }
    const double mean = sum / count;
    for (int t = 0; t < frames; ++t)
        if (use[std::size_t(t)]) sq += (x(0, t) - mean) * (x(0, t) - mean);
    const double sd = std::sqrt(sq / count);

    const Normaliser n = Normaliser::fit(x, use);
    EXPECT_NEAR(n.mean(0), mean, 1e-4);
    EXPECT_NEAR(n.scale(0), 1.0 / sd, 1e-5);
    EXPECT_NEAR(n.mean(1), 7.0f, 1e-6);
    EXPECT_EQ(n.scale(1), 1.0f);  // constant on the chosen frames: no division by 0
    const Eigen::MatrixXf y = n.apply(x);
    double m0 = 0, v0 = 0;
    for (int t = 0; t < frames; ++t)
        if (use[std::size_t(t)]) {
            m0 += y(0, t);
            v0 += double(y(0, t)) * y(0, t);
            EXPECT_EQ(y(1, t), 0.0f);
        }
    EXPECT_NEAR(m0 / count, 0.0, 1e-4);
    EXPECT_NEAR(v0 / count, 1.0, 1e-4);
    for (Eigen::Index i = 0; i < y.size(); ++i) ASSERT_TRUE(std::isfinite(y.data()[i]));

    // All frames when the mask is empty; errors for a wrong-size or empty selection.
    EXPECT_GT(Normaliser::fit(x, {}).mean(0), 50.0f);
    EXPECT_THROW(Normaliser::fit(x, std::vector<uint8_t>(10, 1)), std::invalid_argument);
    EXPECT_THROW(Normaliser::fit(x, std::vector<uint8_t>(frames, 0)), std::invalid_argument);
    EXPECT_THROW(n.apply(Eigen::MatrixXf(3, 5)), std::invalid_argument);
}

TEST(Features, SetsNamesAndShapes) {
    EXPECT_EQ(parseFeatureSet("waveform"), FeatureSet::Waveform);
    EXPECT_EQ(parseFeatureSet("mfcc"), FeatureSet::Mfcc);
    EXPECT_EQ(parseFeatureSet("fbank"), FeatureSet::Fbank);
    EXPECT_EQ(parseFeatureSet("f0e"), FeatureSet::F0e);
    try {
        parseFeatureSet("mfcc39");
        FAIL() << "no UsageError";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("mfcc39"), std::string::npos);
    }
    const Signal s = harmonicTone(200, 0.5);
    for (FeatureSet set : {FeatureSet::Waveform, FeatureSet::Mfcc, FeatureSet::Fbank, FeatureSet::F0e}) {
        const Eigen::MatrixXf f = computeFeatures(set, s);
        const std::vector<std::string> names = featureNames(set);
        EXPECT_EQ(f.rows(), Eigen::Index(names.size())) << featureSetName(set);
        EXPECT_EQ(f.cols(), 50) << featureSetName(set);
        EXPECT_EQ(parseFeatureSet(featureSetName(set)), set);
        for (Eigen::Index i = 0; i < f.size(); ++i) ASSERT_TRUE(std::isfinite(f.data()[i])) << featureSetName(set);
        // Empty and one-sample signals do not crash.
        EXPECT_EQ(computeFeatures(set, signal4k({})).cols(), 0);
        EXPECT_EQ(computeFeatures(set, signal4k({0.5f})).cols(), 1);
    }
    EXPECT_EQ(featureNames(FeatureSet::Mfcc)[12], "energy");
    EXPECT_EQ(featureNames(FeatureSet::Mfcc)[13], "d_c1");
    EXPECT_EQ(featureNames(FeatureSet::Mfcc)[38], "dd_energy");
    // Only mono 4 kHz signals are accepted.
    Signal stereo = s;
    stereo.channels = 2;
    EXPECT_THROW(mfcc39(stereo), std::invalid_argument);
    Signal wrongRate = s;
    wrongRate.rate = 16000;
    EXPECT_THROW(waveformFrames(wrongRate), std::invalid_argument);
    EXPECT_THROW(trackF0(wrongRate), std::invalid_argument);
}
