// headmotion lag on synth corpora with a planted lag: the peak of the energy and MFCC curves
// against pitch is at the planted lag (and at 0 without one), above the chance band; the CSV,
// the plot and the errors of the command.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <tuple>

#include "headmotion/audio.h"
#include "headmotion/lag.h"
#include "headmotion/motion.h"
#include "headmotion/synth.h"
#include "headmotion/table.h"
#include "headmotion/vad.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {

SynthTake plantedTake(const TempDir& dir, double lagMs, uint64_t seed) {
    SynthOptions o;
    o.voice = "builtin";
    o.minTakeSeconds = o.maxTakeSeconds = 90;
    o.lagMs = lagMs;
    return synthCorpus(1.5, seed, dir.file("lag" + std::to_string(int(lagMs))), o).takes.at(0);
}

}  // namespace

TEST(Lag, Slow_FindsThePlantedLagOfTheSynthCorpus) {
    TempDir dir;
    for (const auto& [lagMs, seed] : {std::pair{200.0, 3ull}, std::pair{0.0, 4ull}, std::pair{350.0, 5ull}}) {
        const SynthTake take = plantedTake(dir, lagMs, seed);
        const SpeechAudio speech = loadSpeech(take.wav);
        const MotionTrack head = loadMotion(take.bvh);
        const LagInput in = lagInput(speech.analysis, head.rotvec, head.valid, voiceActivity(speech.analysis), {"energy", "mfcc"});
        const std::vector<LagCurve> curves = lagAnalysis(in);
        ASSERT_EQ(curves.size(), 6u);
        for (const LagCurve& c : curves) {
            ASSERT_EQ(c.lagFrames.size(), 201u);
            if (c.axis != "rx") continue;  // only the pitch follows the speech
            EXPECT_NEAR(c.peakLagMs(), lagMs, 30.0) << c.feature << " planted " << lagMs;
            EXPECT_GT(c.peakR(), c.chanceHigh + 0.2) << c.feature;
        }
        // Levels instead of changes: the low-pass of the rule smears the peak later.
        LagOptions levels;
        levels.prewhiten = false;
        const LagCurve raw = lagAnalysis(in, levels)[0];
        EXPECT_GT(raw.peakLagMs(), lagMs) << "levels peak after the planted lag";
    }
}

TEST(Lag, CommandWritesTheCurvesAPlotAndOneLineErrors) {
    TempDir dir;
    const SynthTake take = plantedTake(dir, 200, 3);
    const std::string csv = dir.file("L.csv");
    const CommandResult r = runCli("lag --audio " + shellQuote(take.wav) + " --mocap " + shellQuote(take.bvh) + " --max-lag 0.5 --out " + shellQuote(csv));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("energy rx: peak r = "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("at  +200 ms"), std::string::npos) << r.out;
    const TextTable t = readTextCsv(csv);
    EXPECT_EQ(t.columns, (std::vector<std::string>{"feature", "axis", "lag_ms", "r", "chance_low", "chance_high"}));
    EXPECT_EQ(t.rows.size(), 9u * 101u);  // 3 features x 3 axes x lags -500..500 ms
    EXPECT_TRUE(fileExists(dir.file("lag.png")));

    const CommandResult feature = runCli("lag --audio " + shellQuote(take.wav) + " --mocap " + shellQuote(take.bvh) + " --features pitch --out " + shellQuote(dir.file("x.csv")));
    EXPECT_EQ(feature.exitCode, 1) << "an unknown word is a usage error";
    EXPECT_NE(feature.err.find("headmotion lag: --features takes energy, f0 and mfcc, not 'pitch'"), std::string::npos) << feature.err;
    writeFile(dir.file("short.csv"), "time,rx,ry,rz\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n");
    const CommandResult shortMotion = runCli("lag --audio " + shellQuote(take.wav) + " --mocap " + shellQuote(dir.file("short.csv")) + " --out " + shellQuote(dir.file("x.csv")));
    EXPECT_EQ(shortMotion.exitCode, 2);
    EXPECT_NE(shortMotion.err.find("short.csv: only 3 frames pair with the audio: --max-lag 1 s is longer than a quarter of that"),
              std::string::npos) << shortMotion.err;
    EXPECT_FALSE(fileExists(dir.file("x.csv")));
    // 90 s of take: a 25 s lag is more than a quarter, a value the take cannot take (exit 2); a lag
    // <= 0 is outside the option's range, a usage error (exit 1).
    for (const auto& [lag, message, code] : {std::tuple<std::string, std::string, int>{"25", "--max-lag 25 s is longer than a quarter", 2},
                                             {"0", "--max-lag must be in [0.01, 600] seconds, got 0", 1},
                                             {"-1", "--max-lag must be in [0.01, 600] seconds, got -1", 1}}) {
        const CommandResult bad = runCli("lag --audio " + shellQuote(take.wav) + " --mocap " + shellQuote(take.bvh) + " --max-lag " + lag + " --out " + shellQuote(dir.file("x.csv")));
        EXPECT_EQ(bad.exitCode, code) << lag;
        EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
        EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    }
    EXPECT_FALSE(fileExists(dir.file("x.csv")));
}
