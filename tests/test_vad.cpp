// Voice activity on constructed signals with known speech/silence stretches, and segments files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/vad.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {

struct Constructed {
    Signal signal;
    std::vector<uint8_t> truth;  // per 100 Hz frame
};

// Alternating pauses and "phrases" of 2..4 s. A phrase is a train of syllables: 120..300 ms
// harmonic bursts (F0 120..280 Hz, level varying over 20 dB) with 20..90 ms gaps inside, as
// real speech has. The pauses hold background noise at `noiseRms` (0 = digital silence).
// truth = frames whose time lies inside a phrase (first syllable start to last syllable end).
Constructed constructed(double noiseRms, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> g(0, 1);
    const int rate = 4000;
    const double seconds = 60.0;
    std::vector<float> x(std::size_t(seconds * rate));
    for (float& v : x) v = float(noiseRms * g(rng));
    std::vector<uint8_t> truth(std::size_t(frameCount(x.size())), 0);
    double t = 1.0 + u(rng);
    while (t < seconds - 5) {
        const double phraseEnd = t + 2.0 + 2.0 * u(rng);
        double s = t;
        while (s < phraseEnd) {
            const double len = 0.12 + 0.18 * u(rng);
            const double f0 = 120 + 160 * u(rng);
            const double amp = 0.3 * std::pow(10.0, -u(rng));  // 0.03 .. 0.3
            const std::size_t a = std::size_t(s * rate), b = std::min(x.size(), std::size_t((s + len) * rate));
            for (std::size_t i = a; i < b; ++i) {
                const double tau = double(i - a) / double(b - a);
                const double envelope = std::sin(M_PI * tau);  // rises and falls within the syllable
                double v = 0;
                for (int h = 1; h <= 6; ++h) v += std::sin(2 * M_PI * h * f0 * double(i) / rate) / h;
                x[i] += float(amp * envelope * v / 2);
            }
            s += len;
            if (s < phraseEnd) s += 0.02 + 0.07 * u(rng);
        }
        for (int f = int(std::ceil(t * 100)); f < int(std::ceil(s * 100)) && f < int(truth.size()); ++f)
            truth[std::size_t(f)] = 1;
        t = s + 1.5 + 2.5 * u(rng);  // pause of 1.5 .. 4 s
    }
    Signal sig;
    sig.rate = rate;
    sig.channels = 1;
    sig.samples = std::move(x);
    return {std::move(sig), std::move(truth)};
}

std::string segmentsError(const std::string& path, int frames = 1000) {
    try {
        readSegments(path, frames);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(Vad, AgreesWithKnownStretchesInNoise) {
    for (unsigned seed : {1u, 2u, 3u}) {
        const Constructed c = constructed(0.002, seed);  // noise ~ -54 dBFS
        const std::vector<uint8_t> mask = voiceActivity(c.signal);
        ASSERT_EQ(mask.size(), c.truth.size());
        const double agree = maskAgreement(mask, c.truth);
        long speech = 0;
        for (uint8_t v : c.truth) speech += v;
        std::printf("VAD seed %u: %.1f %% of %zu frames agree (%ld speech frames)\n", seed, 100 * agree,
                    mask.size(), speech);
        EXPECT_GE(agree, 0.95) << "seed " << seed;
        EXPECT_GT(speech, long(mask.size()) / 4);
    }
}

TEST(Vad, DigitalSilencePausesAndHangover) {
    const Constructed c = constructed(0.0, 5);
    const std::vector<uint8_t> mask = voiceActivity(c.signal);
    EXPECT_GE(maskAgreement(mask, c.truth), 0.95);
    // Gaps inside phrases (< 100 ms) are bridged by the 200 ms hangover: inside a phrase every
    // frame is speaking.
    long insideMisses = 0;
    for (std::size_t t = 0; t < mask.size(); ++t) insideMisses += c.truth[t] && !mask[t];
    EXPECT_LE(insideMisses, long(mask.size()) / 100);

    // Without hangover the same gaps show up as non-speech.
    VadConfig noHang;
    noHang.hangoverFrames = 0;
    noHang.minSpeechFrames = 0;
    const std::vector<uint8_t> raw = voiceActivity(c.signal, noHang);
    long rawMisses = 0;
    for (std::size_t t = 0; t < raw.size(); ++t) rawMisses += c.truth[t] && !raw[t];
    EXPECT_GT(rawMisses, 3 * insideMisses + 20);
}

TEST(Vad, ShortClicksAreNotSpeech) {
    Signal s;
    s.rate = 4000;
    s.channels = 1;
    s.samples.assign(40000, 0.0f);
    std::mt19937 rng(4);
    std::normal_distribution<float> g(0, 0.001f);
    for (float& v : s.samples) v = g(rng);
    for (int i = 0; i < 160; ++i) s.samples[std::size_t(8000 + i)] = 0.5f * std::sin(float(i));  // 40 ms click
    for (int i = 0; i < 8000; ++i) s.samples[std::size_t(20000 + i)] = 0.3f * std::sin(0.3f * float(i));  // 2 s tone
    VadConfig cfg;
    cfg.hangoverFrames = 0;  // so only minSpeechFrames decides
    const std::vector<uint8_t> m = voiceActivity(s, cfg);
    for (int t = 190; t < 215; ++t) EXPECT_EQ(m[std::size_t(t)], 0) << t;
    for (int t = 505; t < 695; ++t) EXPECT_EQ(m[std::size_t(t)], 1) << t;
    EXPECT_TRUE(voiceActivity(Signal{{}, 4000, 1}).empty());
    Signal wrong = s;
    wrong.rate = 8000;
    EXPECT_THROW(voiceActivity(wrong), std::invalid_argument);
}

TEST(Vad, ReadsSegmentsFiles) {
    TempDir dir;
    const std::string p = dir.file("seg.csv");
    writeFile(p, "start,end\n# a comment\n0.5, 1.0\n\n2.00,2.07\r\n9.5,20\n");
    const std::vector<uint8_t> m = readSegments(p, 1000);
    ASSERT_EQ(m.size(), 1000u);
    std::vector<uint8_t> expected(1000, 0);
    for (int t = 50; t < 100; ++t) expected[std::size_t(t)] = 1;    // 0.50 <= t/100 < 1.00
    for (int t = 200; t < 207; ++t) expected[std::size_t(t)] = 1;   // 2.00 .. 2.07 (exclusive)
    for (int t = 950; t < 1000; ++t) expected[std::size_t(t)] = 1;  // clipped at the end
    EXPECT_EQ(m, expected);

    // Audacity label tracks: tab separated with a label, no header.
    writeFile(dir.file("labels.txt"), "0.10\t0.20\tspeech\n");
    const std::vector<uint8_t> l = readSegments(dir.file("labels.txt"), 30);
    for (int t = 0; t < 30; ++t) EXPECT_EQ(l[std::size_t(t)], t >= 10 && t < 20) << t;
}

TEST(Vad, SegmentsErrorsNameFileAndLine) {
    TempDir dir;
    const std::string p = dir.file("seg.csv");
    writeFile(p, "start,end\n0.5,1.0\n1.5,abc\n");
    EXPECT_EQ(segmentsError(p), p + ":line 3, field 2: end 'abc' is not a number");
    writeFile(p, "0.5,1.0\n-1,2\n");
    EXPECT_EQ(segmentsError(p), p + ":line 2, field 1: start -1 s is negative");
    writeFile(p, "start,end\n\n3.0,2.5\n");
    EXPECT_EQ(segmentsError(p), p + ":line 3: end 2.5 s is before start 3.0 s");
    writeFile(p, "0.5,1.0\n0.7\n");
    EXPECT_EQ(segmentsError(p), p + ":line 2: expected 'start,end' in seconds, got '0.7'");
    writeFile(p, "0.5,1.0\nx,2\n");
    EXPECT_EQ(segmentsError(p), p + ":line 2, field 1: start 'x' is not a number");
    writeFile(p, "0.5,inf\n");
    EXPECT_EQ(segmentsError(p), p + ":line 1, field 2: end 'inf' is not a number");
    const std::string missing = dir.file("none.csv");
    EXPECT_EQ(segmentsError(missing), missing + ": no such file");
    // A hostile end time does not allocate or loop past the frame count.
    writeFile(p, "0,1e300\n");
    EXPECT_EQ(readSegments(p, 5), std::vector<uint8_t>(5, 1));
}

TEST(Vad, RealTakeVoicedFramesAreSpeaking) {
    const std::string wav = realTakeWav();
    if (wav.empty()) GTEST_SKIP() << "../shared real take not present";
    const Signal s = loadSpeech(wav).analysis;
    const std::vector<uint8_t> mask = voiceActivity(s);
    // RAPT's voiced frames (shifted one frame, see test_features) are speech by any definition.
    TempDir dir;
    {
        std::ofstream out(dir.file("x.f32"), std::ios::binary);
        out.write(reinterpret_cast<const char*>(s.samples.data()), std::streamsize(s.samples.size() * sizeof(float)));
    }
    const CommandResult r = run("cd " + shellQuote(dir.path()) +
                                " && sptk sopr -m 32768 x.f32 | sptk pitch -a 0 -s 4 -p 40 -L 80 -H 500 -o 1 > f0.f32");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string bytes = readFile(dir.file("f0.f32"));
    std::vector<float> f0(bytes.size() / sizeof(float));
    std::memcpy(f0.data(), bytes.data(), f0.size() * sizeof(float));
    ASSERT_EQ(f0.size(), mask.size());
    long voiced = 0, voicedInside = 0, speaking = 0;
    for (std::size_t t = 0; t + 1 < f0.size(); ++t)
        if (f0[t] > 0) ++voiced, voicedInside += mask[t + 1];
    for (uint8_t v : mask) speaking += v;
    std::printf("real take: %.1f %% of frames speaking; %.1f %% of RAPT-voiced frames inside\n",
                100.0 * double(speaking) / double(mask.size()), 100.0 * double(voicedInside) / double(voiced));
    EXPECT_GE(double(voicedInside) / double(voiced), 0.98);
    EXPECT_LT(double(speaking) / double(mask.size()), 0.95);  // the pauses are found
}
