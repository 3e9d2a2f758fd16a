// Audio loading: formats libsndfile reads, mono mix, 4 kHz resampling, and bad files.
#include <gtest/gtest.h>

#include <cmath>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {

Signal tone(double hz, double seconds, int rate, int channels) {
    Signal s;
    s.rate = rate;
    s.channels = channels;
    const size_t n = size_t(seconds * rate);
    s.samples.resize(n * channels);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < channels; ++c)
            s.samples[i * channels + c] = float(0.5 * std::sin(2 * M_PI * hz * double(i) / rate) * (c == 0 ? 1.0 : 0.5));
    return s;
}

std::string errorOf(const std::string& path) {
    return headmotion::test::inputErrorOf([&] { readAudio(path); });
}

}  // namespace

TEST(Audio, WavRoundTripAndResampleKeepsTone) {
    TempDir dir;
    const Signal stereo = tone(440.0, 2.0, 16000, 2);
    writeWav(dir.file("a.wav"), stereo, true);
    const SpeechAudio a = loadSpeech(dir.file("a.wav"));
    EXPECT_EQ(a.original.channels, 2);
    EXPECT_EQ(a.original.rate, 16000);
    EXPECT_EQ(a.analysis.rate, 4000);
    EXPECT_EQ(a.analysis.channels, 1);
    EXPECT_EQ(a.analysis.frames(), 8000u);
    // Mono = mean of the channels (0.5 and 0.25 amplitude → 0.375); resampling keeps the tone.
    double dot_s = 0, dot_c = 0;
    for (size_t i = 400; i < 7600; ++i) {
        dot_s += a.analysis.samples[i] * std::sin(2 * M_PI * 440.0 * double(i) / 4000);
        dot_c += a.analysis.samples[i] * std::cos(2 * M_PI * 440.0 * double(i) / 4000);
    }
    const double amplitude = 2 * std::hypot(dot_s, dot_c) / 7200.0;
    EXPECT_NEAR(amplitude, 0.375, 0.005);
}

TEST(Audio, ResamplingRemovesContentAboveNyquist) {
    // A 3 kHz tone is above the 2 kHz Nyquist limit of the 4 kHz analysis rate: best-quality
    // sinc conversion must suppress it (a naive decimator would alias it to 1 kHz).
    const Signal s = resample(tone(3000.0, 1.0, 16000, 1), 4000);
    double energy = 0;
    for (size_t i = 200; i < s.samples.size() - 200; ++i) energy += s.samples[i] * s.samples[i];
    EXPECT_LT(std::sqrt(energy / double(s.samples.size() - 400)), 1e-3);
}

TEST(Audio, ReadsFlacAnd24Bit) {
    TempDir dir;
    const Signal t = tone(200.0, 0.5, 8000, 1);
    writeWav(dir.file("t.wav"), t);
    ASSERT_EQ(run("sox " + shellQuote(dir.file("t.wav")) + " -b 24 " + shellQuote(dir.file("t24.wav"))).exitCode, 0);
    ASSERT_EQ(run("sox " + shellQuote(dir.file("t.wav")) + " " + shellQuote(dir.file("t.flac"))).exitCode, 0);
    for (const char* name : {"t24.wav", "t.flac"}) {
        const Signal s = readAudio(dir.file(name));
        ASSERT_EQ(s.frames(), t.frames()) << name;
        for (size_t i = 0; i < s.frames(); ++i) ASSERT_NEAR(s.samples[i], t.samples[i], 1e-4) << name << " sample " << i;
    }
}

TEST(Audio, BadFilesNameTheFile) {
    TempDir dir;
    writeFile(dir.file("empty.wav"), "");
    EXPECT_NE(errorOf(dir.file("empty.wav")).find("empty.wav: empty file"), std::string::npos) << errorOf(dir.file("empty.wav"));
    writeFile(dir.file("text.wav"), "this is not audio at all, just some text\n");
    EXPECT_NE(errorOf(dir.file("text.wav")).find("text.wav:header: not a readable audio file"), std::string::npos)
        << errorOf(dir.file("text.wav"));
    writeWav(dir.file("zero.wav"), Signal{{}, 16000, 1});
    EXPECT_NE(errorOf(dir.file("zero.wav")).find("zero-length audio"), std::string::npos) << errorOf(dir.file("zero.wav"));
    writeWav(dir.file("full.wav"), tone(100.0, 1.0, 16000, 1));
    const std::string full = readFile(dir.file("full.wav"));
    writeFile(dir.file("truncated.wav"), full.substr(0, full.size() / 2));
    EXPECT_NE(errorOf(dir.file("truncated.wav")).find("truncated"), std::string::npos) << errorOf(dir.file("truncated.wav"));
    EXPECT_NE(errorOf(dir.file("missing.wav")).find("missing.wav: no such file"), std::string::npos);
}

TEST(Audio, RealTakeLoads) {
    const std::string wav = realTakeWav();
    if (wav.empty()) GTEST_SKIP() << "../shared not present";
    const SpeechAudio a = loadSpeech(wav);
    EXPECT_EQ(a.original.rate, 16000);
    EXPECT_NEAR(a.analysis.duration(), a.original.duration(), 1e-3);
    EXPECT_NEAR(a.original.duration(), 68.8, 0.1);
}
