#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "headmotion/audio.h"
#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/rotation.h"
#include "headmotion/synth.h"
#include "headmotion/table.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::readFile;
using headmotion::test::TempDir;

namespace {

// Checks one take against the documented rule.
void checkTake(const SynthTake& take) {
    const Signal audio = mixToMono(readAudio(take.wav));
    ASSERT_EQ(audio.rate, 16000);
    EXPECT_NEAR(audio.duration(), take.seconds, 1e-3);

    // Pitch recomputed from the WAV by the rule equals the BVH head's x rotation.
    const Eigen::VectorXd pitch = synthPitch(audio.samples, audio.rate);
    const Bvh bvh = readBvh(take.bvh);
    ASSERT_EQ(bvh.frames(), pitch.size());
    EXPECT_NEAR(bvh.rate(), 100.0, 1e-9);
    const auto q = globalOrientations(bvh, findJoint(bvh, "Head"));
    const Table rule = readCsv(take.rule);
    ASSERT_EQ(rule.rows.rows(), pitch.size());
    double worstPitch = 0, worstRule = 0;
    for (Eigen::Index k = 0; k < pitch.size(); ++k) {
        const Eigen::Vector3d r = rotvecFromQuat(q[std::size_t(k)]);
        worstPitch = std::max(worstPitch, std::abs(r.x() - pitch[k]));
        worstRule = std::max(worstRule, (r - rule.rows.block<1, 3>(k, 1).transpose()).norm());
    }
    EXPECT_LT(worstPitch, 1e-6);
    EXPECT_LT(worstRule, 1e-6);
    // Pitch is driven by the speech: it has a real range (a few degrees).
    EXPECT_GT(pitch.maxCoeff() - pitch.minCoeff(), 0.02);

    // headMotion gives the rule's rotations relative to their mean orientation.
    std::vector<Eigen::Quaterniond> truth;
    for (Eigen::Index k = 0; k < rule.rows.rows(); ++k) truth.push_back(quatFromRotvec(rule.rows.block<1, 3>(k, 1).transpose()));
    const Eigen::Matrix3Xd expected = relativeRotvecs(truth, meanOrientation(truth));
    const MotionTrack m = headMotion(bvh);
    ASSERT_EQ(m.frames(), expected.cols());
    EXPECT_LT((m.rotvec - expected).cwiseAbs().maxCoeff(), 1e-6);

    // Silence where segments.csv says there is no speech, sound where it says there is.
    const Table seg = readCsv(take.segments);
    ASSERT_EQ(seg.columns, (std::vector<std::string>{"start", "end"}));
    ASSERT_EQ(seg.rows.rows(), take.utterances);
    ASSERT_GE(take.utterances, 2);
    double previousEnd = 0;
    const auto& x = audio.samples;
    auto sampleAt = [&](double t) { return std::min(x.size(), std::size_t(std::max(0.0, t) * audio.rate)); };
    for (Eigen::Index i = 0; i < seg.rows.rows(); ++i) {
        const double start = seg.rows(i, 0), end = seg.rows(i, 1);
        ASSERT_LT(start, end);
        EXPECT_GE(start - previousEnd, i == 0 ? 0.29 : 0.29) << "pause before utterance " << i;
        double silent = 0;
        for (std::size_t s = sampleAt(previousEnd + 0.002); s < sampleAt(start - 0.002); ++s) silent = std::max(silent, double(std::abs(x[s])));
        EXPECT_LT(silent, 1e-4) << "between utterances " << i - 1 << " and " << i;
        double energy = 0;
        const std::size_t a = sampleAt(start), b = sampleAt(end);
        for (std::size_t s = a; s < b; ++s) energy += double(x[s]) * x[s];
        EXPECT_GT(std::sqrt(energy / double(b - a)), 0.01) << "utterance " << i;
        previousEnd = end;
    }
    EXPECT_LE(previousEnd, take.seconds);
    double tail = 0;
    for (std::size_t s = sampleAt(previousEnd + 0.002); s < x.size(); ++s) tail = std::max(tail, double(std::abs(x[s])));
    EXPECT_LT(tail, 1e-4);
}

}  // namespace

TEST(Synth, TakesFollowTheRuleAndHaveSilenceWhereSegmentsSay) {
    TempDir dir;
    const auto t0 = std::chrono::steady_clock::now();
    const SynthReport r = synthCorpus(0.75, 7, dir.path());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NEAR(r.totalSeconds, 45.0, 1e-3);
    ASSERT_EQ(r.takes.size(), 1u);
    EXPECT_TRUE(headmotion::test::fileExists(dir.file("rule.txt")));
    EXPECT_NE(readFile(dir.file("rule.txt")).find("pitch[k] = 0.01"), std::string::npos);
    EXPECT_GT(r.speechSeconds, 10.0);
    EXPECT_LT(r.speechSeconds, r.totalSeconds);
    EXPECT_LT(seconds, 20.0);
    for (const SynthTake& take : r.takes) checkTake(take);
    // No temporary folder left behind.
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".synth-tmp"), std::string::npos);
}

TEST(Synth, SameSeedSameBytesOtherSeedOtherSpeech) {
    TempDir a, b, c;
    const SynthReport ra = synthCorpus(0.4, 42, a.path());
    const SynthReport rb = synthCorpus(0.4, 42, b.path());
    const SynthReport rc = synthCorpus(0.4, 43, c.path());
    ASSERT_EQ(ra.takes.size(), rb.takes.size());
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(a.path())) {
        const std::string name = e.path().filename().string();
        EXPECT_EQ(readFile(a.file(name)), readFile(b.file(name))) << name;
        ++files;
    }
    EXPECT_EQ(files, 5);  // wav, bvh, segments, rule, rule.txt
    EXPECT_NE(readFile(a.file("take_000.wav")), readFile(c.file("take_000.wav")));
    EXPECT_NE(readFile(a.file("take_000.bvh")), readFile(c.file("take_000.bvh")));
}

TEST(Synth, SeveralTakesAndTheBuiltinVoiceFollowTheRuleToo) {
    TempDir dir;
    SynthOptions o;
    o.voice = "builtin";
    o.minTakeSeconds = 15;
    o.maxTakeSeconds = 20;
    const SynthReport r = synthCorpus(0.75, 3, dir.path(), o);
    EXPECT_EQ(r.engine, "builtin");
    EXPECT_GE(r.takes.size(), 2u);
    EXPECT_NEAR(r.totalSeconds, 45.0, 1e-3);
    for (const SynthTake& take : r.takes) {
        EXPECT_GE(take.seconds, 15.0 - 1e-9);
        checkTake(take);
    }
}

TEST(Synth, BadArgumentsAreRejected) {
    TempDir dir;
    EXPECT_THROW(synthCorpus(0, 1, dir.path()), UsageError);
    SynthOptions o;
    o.voice = "nope";
    EXPECT_THROW(synthCorpus(1, 1, dir.path(), o), UsageError);
    headmotion::test::writeFile(dir.file("file"), "x");
    EXPECT_THROW(synthCorpus(0.1, 1, dir.file("file")), InputError);
}

// --lag-ms: the planted pitch is the undelayed one L ms later (up to the mean, which each take
// removes over its own frames), the BVH carries it, and rule.txt says so.
TEST(Synth, ALagDelaysThePlantedPitchByWholeFrames) {
    TempDir dir;
    SynthOptions o;
    o.voice = "builtin";
    o.minTakeSeconds = o.maxTakeSeconds = 12;
    o.lagMs = 200;
    const SynthReport r = synthCorpus(0.2, 5, dir.path(), o);
    ASSERT_EQ(r.takes.size(), 1u);
    const Signal audio = mixToMono(readAudio(r.takes[0].wav));
    const Eigen::VectorXd now = synthPitch(audio.samples, audio.rate), later = synthPitch(audio.samples, audio.rate, 200);
    ASSERT_EQ(now.size(), later.size());
    const double offset = later[100] - now[80];
    double worst = 0;
    for (Eigen::Index k = 20; k < now.size(); ++k) worst = std::max(worst, std::abs(later[k] - now[k - 20] - offset));
    EXPECT_LT(worst, 1e-12);
    EXPECT_GT((later - now).cwiseAbs().maxCoeff(), 1e-3) << "the lag changed nothing";
    const Bvh bvh = readBvh(r.takes[0].bvh);
    const auto q = globalOrientations(bvh, findJoint(bvh, "Head"));
    double bvhWorst = 0;
    for (Eigen::Index k = 0; k < later.size(); ++k) bvhWorst = std::max(bvhWorst, std::abs(rotvecFromQuat(q[std::size_t(k)]).x() - later[k]));
    EXPECT_LT(bvhWorst, 1e-6);
    EXPECT_NE(readFile(r.ruleFile).find("d[k]     = s[max(0, k - 20)]"), std::string::npos) << readFile(r.ruleFile);
    EXPECT_NE(readFile(r.ruleFile).find("lag 200 ms"), std::string::npos);
    const headmotion::test::CommandResult bad = headmotion::test::runCli("synth --lag-ms 2500 --out " + headmotion::test::shellQuote(dir.file("x")));
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_NE(bad.err.find("--lag-ms must be in [0, 2000]"), std::string::npos) << bad.err;
}

// --rule: the other couplings. "onset" nods only on rises of loudness (never below its own
// minimum between them); "two-axis" turns the yaw too, 100 ms after the nod; the BVH carries
// both, rule.txt says which; an unknown rule is a one-line error.
TEST(Synth, OtherRulesCoupleOnsetsOrTwoAxesAtTwoLags) {
    TempDir dir;
    SynthOptions o;
    o.voice = "builtin";
    o.minTakeSeconds = o.maxTakeSeconds = 12;
    o.lagMs = 150;
    o.rule = "two-axis";
    const SynthReport r = synthCorpus(0.2, 6, dir.file("two"), o);
    const Signal audio = mixToMono(readAudio(r.takes[0].wav));
    const SynthCoupling two = synthCoupling(audio.samples, audio.rate, o);
    EXPECT_EQ(two.pitch, synthPitch(audio.samples, audio.rate, 150));
    ASSERT_EQ(two.yaw.size(), two.pitch.size());
    EXPECT_GT(two.yaw.cwiseAbs().maxCoeff(), 0.01);
    // The yaw's term is a slower envelope 250 ms late: it correlates best with the nod 100 ms earlier.
    auto corr = [&](Eigen::Index shift) {
        const Eigen::Index n = two.pitch.size() - shift;
        const Eigen::VectorXd a = two.pitch.head(n).array() - two.pitch.head(n).mean();
        const Eigen::VectorXd b = two.yaw.tail(n).array() - two.yaw.tail(n).mean();
        return a.dot(b) / std::sqrt(a.squaredNorm() * b.squaredNorm());
    };
    EXPECT_LT(corr(10), corr(0));  // negative gain: the yaw turns away as the voice swells
    EXPECT_LT(corr(10), -0.8);
    const Bvh bvh = readBvh(r.takes[0].bvh);
    const auto q = globalOrientations(bvh, findJoint(bvh, "Head"));
    double worst = 0;
    for (Eigen::Index k = 0; k < two.pitch.size(); ++k) worst = std::max(worst, std::abs(rotvecFromQuat(q[std::size_t(k)]).x() - two.pitch[k]));
    EXPECT_LT(worst, 1e-6);
    EXPECT_NE(readFile(r.ruleFile).find("v[k]     = -0.01 * (q[max(0, k - 25)]"), std::string::npos) << readFile(r.ruleFile);

    o.rule = "onset";
    o.lagMs = 0;
    const SynthCoupling onset = synthCoupling(audio.samples, audio.rate, o);
    EXPECT_EQ(onset.yaw.cwiseAbs().maxCoeff(), 0.0);
    const double floor = onset.pitch.minCoeff();
    long atFloor = 0;
    for (Eigen::Index k = 0; k < onset.pitch.size(); ++k) atFloor += onset.pitch[k] == floor ? 1 : 0;
    EXPECT_GT(atFloor, onset.pitch.size() / 4) << "most frames are no rise";

    o.rule = "nod";
    EXPECT_THROW(synthCorpus(0.2, 6, dir.file("bad"), o), UsageError);
    const headmotion::test::CommandResult bad = headmotion::test::runCli("synth --rule nod --out " + headmotion::test::shellQuote(dir.file("x")));
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_NE(bad.err.find("headmotion synth: --rule is energy, onset or two-axis, not 'nod'"), std::string::npos) << bad.err;
}
