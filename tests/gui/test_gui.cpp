// headmotion-gui under Xvfb: a tiny experiment folder made here (ground truth, two predictions,
// a WAV), N frames, a screenshot; the picture is not blank and every head's viewport drew. The
// real take: the experiment run from the window (--take, in its worker), then 5 s of playback.
// Bad input (a NaN in a motion CSV, a truncated .glb, a missing take) shows a message in the
// window (its red text is in the screenshot) and the GUI goes on; a bad command line exits 2.
#include <gtest/gtest.h>
#include "build_paths.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "headmotion/audio.h"
#include "test_support.h"
#include "video_writer.h"

using namespace headmotion;
using namespace headmotion::test;
namespace fs = std::filesystem;

namespace {

bool haveXvfb() { return run("command -v xvfb-run").exitCode == 0; }

// time,rx,ry,rz,speaking at 100 Hz from `start` for `seconds`: a slow nod and turn.
void writeTrack(const std::string& path, double start, double seconds, double amplitude, double phase) {
    std::ostringstream s;
    s << "time,rx,ry,rz,speaking\n";
    for (int i = 0; i < int(seconds * 100); ++i) {
        const double t = start + i / 100.0;
        s << t << "," << amplitude * std::sin(2.1 * t + phase) << "," << amplitude * std::sin(1.3 * t + phase) << ","
          << 0.3 * amplitude * std::cos(0.7 * t) << "," << (std::fmod(t, 2.0) < 1.4 ? 1 : 0) << "\n";
    }
    writeFile(path, s.str());
}

// A 10 s take; the experiment's test split is 1-9 s, its validation split 0-1 s.
void writeExperiment(const TempDir& dir) {
    Signal wav;
    wav.rate = 16000;
    for (int i = 0; i < 10 * wav.rate; ++i) {
        const double t = double(i) / wav.rate;
        wav.samples.push_back(float(0.4 * std::sin(2 * M_PI * 180 * t) * (0.5 + 0.5 * std::sin(2 * M_PI * 1.5 * t))));
    }
    writeWav(dir.file("take.wav"), wav);
    FakeExperiment spec;
    spec.audio = {dir.file("take.wav")};
    spec.pieces = {{kValid, 0, 0, 100}, {kTest, 0, 100, 800}};
    spec.systems = {{"cccae", 2.1}, {"mfcc", 3.3}};
    writeFakeExperiment(dir.file("exp"), spec);
}

CommandResult runGui(const std::string& args) {
    return run("xvfb-run -a -s '-screen 0 1600x900x24' " + shellQuote(HEADMOTION_GUI) + " --head " +
               shellQuote(HEADMOTION_FALLBACK_HEAD) + " " + args);
}

struct ViewportLine {
    std::string name;
    int x = 0, y = 0, w = 0, h = 0;
};

std::vector<ViewportLine> viewports(const std::string& out) {
    std::vector<ViewportLine> v;
    std::istringstream in(out);
    std::string word;
    while (in >> word)
        if (word == "viewport") {
            ViewportLine l;
            in >> l.name >> l.x >> l.y >> l.w >> l.h;
            v.push_back(l);
        }
    return v;
}

struct Picture {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;
    const uint8_t* at(int x, int y) const { return &rgba[(std::size_t(y) * width + x) * 4]; }
};

Picture readPicture(const std::string& png) {
    Picture p;
    p.rgba = render::readPng(png, p.width, p.height);
    return p;
}

std::size_t distinctColours(const Picture& p) {
    std::set<uint32_t> colours;
    for (std::size_t i = 0; i < p.rgba.size(); i += 4) colours.insert(uint32_t(p.rgba[i]) << 16 | uint32_t(p.rgba[i + 1]) << 8 | p.rgba[i + 2]);
    return colours.size();
}

// Of the heads' silhouette pixels (not background, a background pixel beside them; background:
// within 3 levels of the viewport's bottom-right corner), the fraction that are blends: closer to
// the background than 0.7 times the pixel two steps further in. Multisampling mixes a partly
// covered pixel with the background, so the fraction rises; it does not depend on the pose the
// heads have at the frame, which the real-time clock decides.
double blendedSilhouetteFraction(const Picture& p, const std::vector<ViewportLine>& heads) {
    long edges = 0, blended = 0;
    for (const ViewportLine& h : heads) {
        const uint8_t* bg = p.at(h.x + h.w - 3, h.y + h.h - 3);
        auto fromBg = [&](int x, int y) {
            const uint8_t* c = p.at(x, y);
            int d = 0;
            for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(c[k]) - int(bg[k])));
            return d;
        };
        for (int y = std::max(2, h.y + 2); y < std::min(p.height - 2, h.y + h.h - 2); ++y)
            for (int x = std::max(2, h.x + 2); x < std::min(p.width - 2, h.x + h.w - 2); ++x) {
                const int d = fromBg(x, y);
                if (d <= 3) continue;
                for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                    if (fromBg(x + dx, y + dy) > 3) continue;
                    const int inner = fromBg(x - 2 * dx, y - 2 * dy);
                    if (inner <= 3) break;
                    ++edges;
                    if (double(d) < 0.7 * double(inner)) ++blended;
                    break;
                }
            }
    }
    return edges > 0 ? double(blended) / double(edges) : 0.0;
}

// The fraction of a head's viewport that differs from its background (the bottom-right corner).
double drawnFraction(const Picture& pic, const ViewportLine& h) {
    const uint8_t* corner = pic.at(h.x + h.w - 3, h.y + h.h - 3);
    long drawn = 0;
    for (int y = h.y; y < h.y + h.h; ++y)
        for (int x = h.x; x < h.x + h.w; ++x) {
            const uint8_t* p = pic.at(x, y);
            int d = 0;
            for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(corner[c])));
            drawn += d > 24;
        }
    return double(drawn) / (double(h.w) * h.h);
}

// The picture is not blank and every head's viewport has the head drawn over a good part of it.
void expectEveryHeadDrawn(const std::string& png, const std::vector<ViewportLine>& heads, int width, int height) {
    const Picture pic = readPicture(png);
    ASSERT_EQ(pic.width, width);
    ASSERT_EQ(pic.height, height);
    EXPECT_GT(distinctColours(pic), 200u) << "the picture is (nearly) blank";
    for (const auto& h : heads) {
        ASSERT_GT(h.w, 20);
        ASSERT_GT(h.h, 20);
        ASSERT_LE(h.x + h.w, width);
        ASSERT_LE(h.y + h.h, height);
        EXPECT_GT(drawnFraction(pic, h), 0.05) << h.name << " viewport has (almost) nothing drawn";
    }
}

// Pixels of the message text colour (IM_COL32(255, 110, 100)) below the heads: the error is in
// the window, not only on stderr.
long messagePixels(const Picture& p) {
    long n = 0;
    for (int y = p.height / 2; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const uint8_t* c = p.at(x, y);
            n += c[0] > 225 && c[1] >= 90 && c[1] <= 130 && c[2] >= 80 && c[2] <= 120;
        }
    return n;
}

double playhead(const std::string& out, double& start, double& end) {
    const std::size_t at = out.find("playhead ");
    double t = -1;
    start = end = -1;
    if (at != std::string::npos) std::sscanf(out.c_str() + at, "playhead %lf s (span %lf to %lf s)", &t, &start, &end);
    return t;
}

}  // namespace

TEST(Gui, ScreenshotOfAnExperimentShowsEveryHead) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeExperiment(dir);
    const std::string png = dir.file("shot.png");
    const CommandResult r = runGui("--experiment " + shellQuote(dir.file("exp")) + " --audio " + shellQuote(dir.file("take.wav")) +
                                   " --size 1280x720 --frames 40 --screenshot " + shellQuote(png));
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_EQ(r.err.find("headmotion-gui:"), std::string::npos) << r.err;  // no message reported

    const std::vector<ViewportLine> heads = viewports(r.out);
    ASSERT_EQ(heads.size(), 3u) << r.out;
    std::set<std::string> names;
    for (const auto& h : heads) names.insert(h.name);
    EXPECT_EQ(names, (std::set<std::string>{"groundtruth", "cccae", "mfcc"}));

    expectEveryHeadDrawn(png, heads, 1280, 720);
}

// Each --aa smooths the heads' edges as it says (the share of silhouette pixels blended with the
// background): FXAA and 4x MSAA close to each other and far above none; auto on llvmpipe is FXAA,
// and says so on stderr.
TEST(Gui, AntiAliasingOptionSmoothsTheHeadsAndAutoIsFxaaOnLlvmpipe) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeExperiment(dir);
    std::map<std::string, double> blends;
    for (const std::string aa : {"none", "msaa4", "fxaa", "auto"}) {
        const std::string png = dir.file("aa-" + aa + ".png");
        const CommandResult r = runGui("--experiment " + shellQuote(dir.file("exp")) + " --audio " + shellQuote(dir.file("take.wav")) +
                                       " --size 640x360 --aa " + aa + " --frames 30 --screenshot " + shellQuote(png));
        ASSERT_EQ(r.exitCode, 0) << aa << r.out << r.err;
        const Picture pic = readPicture(png);
        const std::vector<ViewportLine> heads = viewports(r.out);
        ASSERT_EQ(heads.size(), 3u) << aa << r.out;
        for (const auto& h : heads) ASSERT_GT(drawnFraction(pic, h), 0.05) << aa << ": " << h.name << " not drawn";
        blends[aa] = blendedSilhouetteFraction(pic, heads);
        if (aa == "auto") {
            EXPECT_NE(r.err.find("anti-aliasing: fxaa (auto: software GL"), std::string::npos) << r.err;
        }
    }
    const double none = blends["none"], four = blends["msaa4"], fxaa = blends["fxaa"];
    EXPECT_GT(four, none + 0.1) << "no smoother edges with --aa msaa4: " << none << " / " << four;
    EXPECT_LT(std::fabs(fxaa - four), std::fabs(fxaa - none)) << none << " / " << fxaa << " / " << four;
    EXPECT_LT(std::fabs(blends["auto"] - fxaa), std::fabs(blends["auto"] - none)) << none << " / " << blends["auto"] << " / " << fxaa;
}

// The same UI code drawn headless (OSMesa) by the CLI, no X server involved.
TEST(Gui, HeadlessScreenshotCommandDrawsTheGui) {
    TempDir dir;
    writeExperiment(dir);
    const std::string png = dir.file("headless.png");
    const std::string common = "screenshot --experiment " + shellQuote(dir.file("exp")) + " --audio " + shellQuote(dir.file("take.wav")) +
                               " --head " + shellQuote(HEADMOTION_FALLBACK_HEAD) + " --size 1280x720";
    const CommandResult r = runCli(common + " --time 3 --out " + shellQuote(png));
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
    const std::vector<ViewportLine> heads = viewports(r.out);
    std::set<std::string> names;
    for (const auto& h : heads) names.insert(h.name);
    EXPECT_EQ(names, (std::set<std::string>{"groundtruth", "cccae", "mfcc"}));
    expectEveryHeadDrawn(png, heads, 1280, 720);
    // The panel is there too: the timeline's playhead colour and the plot lines below the heads.
    const Picture pic = readPicture(png);
    EXPECT_GT(distinctColours(pic), 200u);

    // A time off the timeline is a value the experiment cannot take, and a folder that is not an
    // experiment names its file: both exit 2 (docs/conventions.md).
    const CommandResult late = runCli(common + " --time 99 --out " + shellQuote(dir.file("late.png")));
    EXPECT_EQ(late.exitCode, 2);
    EXPECT_NE(late.err.find("--time 99 is outside the experiment's timeline"), std::string::npos) << late.err;
    EXPECT_FALSE(fileExists(dir.file("late.png")));
    const CommandResult none = runCli("screenshot --experiment " + shellQuote(dir.path()) + " --out " + shellQuote(dir.file("none.png")));
    EXPECT_EQ(none.exitCode, 2) << none.err;
    EXPECT_NE(none.err.find(dir.path()), std::string::npos) << none.err;
    EXPECT_FALSE(fileExists(dir.file("none.png")));
}

TEST(Gui, BadExperimentShowsAMessageAndKeepsRunning) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    std::filesystem::create_directories(dir.file("empty"));
    const std::string png = dir.file("shot.png");
    const CommandResult r = runGui("--experiment " + shellQuote(dir.file("empty")) + " --frames 3 --screenshot " + shellQuote(png));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("config.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not an experiment folder"), std::string::npos) << r.err;
    EXPECT_TRUE(fileExists(png));
    EXPECT_TRUE(viewports(r.out).empty()) << r.out;
}

TEST(Gui, BadMotionFileNamesTheFrame) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeFile(dir.file("bad.csv"), "time,rx,ry,rz\n0,0,0,0\n0.01,nan,0,0\n");
    writeTrack(dir.file("good.csv"), 0.0, 2.0, 0.2, 0.0);
    const CommandResult r = runGui("--motion gt=" + shellQuote(dir.file("good.csv")) + " --motion bad=" + shellQuote(dir.file("bad.csv")) +
                                   " --frames 3 --screenshot " + shellQuote(dir.file("shot.png")));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("bad.csv"), std::string::npos) << r.err;
    const std::vector<ViewportLine> heads = viewports(r.out);
    ASSERT_EQ(heads.size(), 1u) << r.out;  // the good track is still shown
    EXPECT_EQ(heads[0].name, "gt");
}

TEST(Gui, RealTakeExperimentRunsInTheWindowThenPlaysFiveSeconds) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    if (sharedDir().empty() || realTakeWav().empty()) GTEST_SKIP() << "../shared (the real take) is missing";
    TempDir dir;
    const std::string exp = dir.file("exp"), png = dir.file("shot.png");
    writeFile(dir.file("one-epoch.json"), "{\"quick_epochs\": 1}\n");  // the run's length is not what is tested
    const CommandResult r = runGui("--take " + shellQuote(realTakeWav() + ":" + realTakeBvh()) + " --quick --config " +
                                   shellQuote(dir.file("one-epoch.json")) + " --out " + shellQuote(exp) +
                                   " --size 1280x720 --wait --seconds 5 --screenshot " + shellQuote(png));
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_EQ(r.err.find("headmotion-gui:"), std::string::npos) << r.err;  // no message reported
    EXPECT_TRUE(fileExists(exp + "/groundtruth_test.csv")) << "the experiment did not finish into --out";
    EXPECT_TRUE(fileExists(exp + "/models/cccae.hmm"));

    // The window opened the result: ground truth and the six systems, each drew a head.
    const std::vector<ViewportLine> heads = viewports(r.out);
    std::set<std::string> names;
    for (const auto& h : heads) names.insert(h.name);
    EXPECT_EQ(names, (std::set<std::string>{"groundtruth", "mfcc", "mfcc_pf", "ae", "ae_pf", "cccae", "cccae_pf"})) << r.out;
    const Picture pic = readPicture(png);
    ASSERT_EQ(pic.width, 1280);
    ASSERT_EQ(pic.height, 720);
    EXPECT_GT(distinctColours(pic), 200u) << "the picture is (nearly) blank";
    for (const auto& h : heads) {
        ASSERT_GT(h.w, 20);
        ASSERT_LE(h.x + h.w, pic.width);
        ASSERT_LE(h.y + h.h, pic.height);
        EXPECT_GT(drawnFraction(pic, h), 0.05) << h.name << " viewport has (almost) nothing drawn";
    }
    // 5 s of playback of the test split (10.3 s long, so no wrap): the playhead moved ~5 s.
    double start = 0, end = 0;
    const double t = playhead(r.out, start, end);
    EXPECT_GT(end - start, 6.0) << r.out;
    EXPECT_NEAR(t - start, 5.0, 0.6) << r.out;
}

// There is no sound card here: the silent clock, and the window says so. With ALSA's null device
// as the default (a HOME whose .asoundrc says so), PortAudio opens and drives the clock. The null
// device takes samples far faster than real time (it calls back ~500,000 times a second) and the
// playhead loops, so what is checked is free of timing: the device took audio and the playhead
// read in the frames (--clock-log) was not always the same. (It once stayed at the seek of
// --seconds for the whole run: a DAC-time report lost against the seek, audio_clock.cpp.)
TEST(Gui, AudioClockFallsBackToSilentAndUsesPortAudioWhenADeviceOpens) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeExperiment(dir);
    const std::string args = "--experiment " + shellQuote(dir.file("exp")) + " --audio " + shellQuote(dir.file("take.wav")) + " --seconds 2";
    const CommandResult silent = runGui(args + " --screenshot " + shellQuote(dir.file("silent.png")));
    ASSERT_EQ(silent.exitCode, 0) << silent.err;
    EXPECT_NE(silent.out.find("silent clock, 0 audio frames played"), std::string::npos) << silent.out;
    // A quiet start: the back-ends' probing (ALSA, JACK) stays off the terminal, one line says why
    // the clock is silent (and, as a picture is saved, one how its heads are anti-aliased).
    EXPECT_EQ(std::count(silent.err.begin(), silent.err.end(), '\n'), 2) << silent.err;
    EXPECT_NE(silent.err.find("\nanti-aliasing: "), std::string::npos) << silent.err;
    EXPECT_EQ(silent.err.rfind("no sound device (PortAudio: ", 0), 0u) << silent.err;
    EXPECT_NE(silent.err.find("): silent clock\n"), std::string::npos) << silent.err;
    double start = 0, end = 0;
    EXPECT_NEAR(playhead(silent.out, start, end) - start, 2.0, 0.5) << silent.out;

    writeFile(dir.file(".asoundrc"), "pcm.!default { type null }\n");
    const CommandResult audio = run("HOME=" + shellQuote(dir.path()) + " xvfb-run -a -s '-screen 0 1600x900x24' " + shellQuote(HEADMOTION_GUI) +
                                    " --head " + shellQuote(HEADMOTION_FALLBACK_HEAD) + " " + args + " --clock-log " +
                                    shellQuote(dir.file("clock.csv")));
    ASSERT_EQ(audio.exitCode, 0) << audio.err;
    if (audio.out.find("portaudio clock") == std::string::npos) GTEST_SKIP() << "ALSA's null device did not open here: " << audio.out;
    EXPECT_EQ(std::count(audio.err.begin(), audio.err.end(), '\n'), 1) << audio.err;
    EXPECT_EQ(audio.err.rfind("sound: ", 0), 0u) << audio.err;
    long long played = 0;
    const std::size_t at = audio.out.find("portaudio clock, ");
    ASSERT_NE(at, std::string::npos) << audio.out;
    std::sscanf(audio.out.c_str() + at, "portaudio clock, %lld audio frames played", &played);
    EXPECT_GT(played, 0) << audio.out;
    const double t = playhead(audio.out, start, end);
    EXPECT_GE(t, start) << audio.out;
    EXPECT_LE(t, end) << audio.out;
    std::istringstream log(readFile(dir.file("clock.csv")));
    std::string line;
    std::getline(log, line);  // header
    std::set<std::string> playheads;
    std::size_t frames = 0;
    for (; std::getline(log, line); ++frames) playheads.insert(line.substr(line.rfind(',') + 1));
    EXPECT_GE(frames, 2u) << audio.out;
    EXPECT_GE(playheads.size(), 2u) << "the playhead never moved in " << frames << " frames: " << audio.out;
}

TEST(Gui, TruncatedHeadShowsTheErrorInTheWindow) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    const std::string glb = readFile(HEADMOTION_FALLBACK_HEAD);
    ASSERT_GT(glb.size(), 400u);
    writeFile(dir.file("cut.glb"), glb.substr(0, glb.size() / 3));
    writeTrack(dir.file("good.csv"), 0.0, 2.0, 0.2, 0.0);
    const std::string png = dir.file("shot.png");
    const CommandResult r = run("xvfb-run -a -s '-screen 0 1600x900x24' " + shellQuote(HEADMOTION_GUI) + " --head " + shellQuote(dir.file("cut.glb")) +
                                " --motion gt=" + shellQuote(dir.file("good.csv")) + " --size 1280x720 --frames 5 --screenshot " + shellQuote(png));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("headmotion-gui: head: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cut.glb"), std::string::npos) << r.err;
    EXPECT_GT(messagePixels(readPicture(png)), 30) << "no message text in the window";
}

TEST(Gui, NanInAMotionCsvShowsTheErrorInTheWindow) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeFile(dir.file("bad.csv"), "time,rx,ry,rz\n0,0,0,0\n0.01,nan,0,0\n");
    writeTrack(dir.file("good.csv"), 0.0, 2.0, 0.2, 0.0);
    const std::string png = dir.file("shot.png");
    const CommandResult r = runGui("--motion gt=" + shellQuote(dir.file("good.csv")) + " --motion bad=" + shellQuote(dir.file("bad.csv")) +
                                   " --size 1280x720 --frames 5 --screenshot " + shellQuote(png));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("bad.csv"), std::string::npos) << r.err;
    const Picture pic = readPicture(png);
    EXPECT_GT(messagePixels(pic), 30) << "no message text in the window";
    // The same run without the bad file has no message text: the pixels are the message's.
    const CommandResult clean = runGui("--motion gt=" + shellQuote(dir.file("good.csv")) + " --size 1280x720 --frames 5 --screenshot " +
                                       shellQuote(dir.file("clean.png")));
    ASSERT_EQ(clean.exitCode, 0) << clean.err;
    EXPECT_LT(messagePixels(readPicture(dir.file("clean.png"))), 5);
}

TEST(Gui, MissingTakeFailsTheExperimentInTheWindowAndGoesOn) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    const CommandResult r = runGui("--take " + shellQuote(dir.file("nope.wav") + ":" + dir.file("nope.bvh")) + " --out " +
                                   shellQuote(dir.file("exp")) + " --wait --frames 3 --screenshot " + shellQuote(dir.file("shot.png")));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("headmotion-gui: experiment: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("nope.wav"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("exp")));
    EXPECT_GT(messagePixels(readPicture(dir.file("shot.png"))), 30);
}

// The viewer's command line goes through the CLI's parser: a malformed option exits 1 with one
// line naming it, as every headmotion command does (docs/conventions.md).
TEST(Gui, BadCommandLineExitsOneWithOneLineNamingTheOption) {
    for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
             {"--frames x", "headmotion-gui: --frames needs a whole number, got 'x'"},
             {"--frames 0", "headmotion-gui: --frames needs a whole number from 1"},
             {"--screenshot a.png", "headmotion-gui: --screenshot needs --frames N"},
             {"--take a.wav", "headmotion-gui: --take needs AUDIO:MOTION"},
             {"--benchmark 0", "headmotion-gui: --benchmark needs seconds, more than 0"},
             {"--aa msaa8", "headmotion-gui: --aa is auto, fxaa, msaa4 or none, not 'msaa8'"},
             {"--blink sometimes", "headmotion-gui: --blink is on or off, not 'sometimes'"},
             {"--threads 0", "headmotion-gui: --threads must be a whole number in [1, 256], got '0'"},
             {"--alpha 101", "headmotion-gui: --alpha must be in [0, 100], got '101'"},
             {"--size 10x10", "headmotion-gui: --size needs WIDTHxHEIGHT"},
             {"--lod", "headmotion-gui: --lod needs a value"},
             {"--play --play", "headmotion-gui: --play given twice"},
             {"--lookahead 26", "headmotion-gui: --lookahead must be a whole number in [0, 25], got '26'"},
             {"--live-play", "headmotion-gui: --live-play goes with --live-from"},
             {"--live --live-from a.wav", "headmotion-gui: --live and --live-from contradict each other"},
             {"--bogus", "headmotion-gui: unknown option --bogus"},
             {"stray", "headmotion-gui: unexpected argument 'stray'"}}) {
        const CommandResult r = run(shellQuote(HEADMOTION_GUI) + " " + options);
        EXPECT_EQ(r.exitCode, 1) << options;
        EXPECT_EQ(r.err.rfind(message, 0), 0u) << options << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << options << ": " << r.err;
    }
    const CommandResult help = run(shellQuote(HEADMOTION_GUI) + " --help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.out.find("usage: headmotion-gui [options]"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("in the window:\n  Space "), std::string::npos) << help.out;
}

TEST(Gui, JawMorphNamingNoTargetShowsTheErrorInTheWindow) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeTrack(dir.file("good.csv"), 0.0, 2.0, 0.2, 0.0);
    const CommandResult r = run("xvfb-run -a -s '-screen 0 1280x720x24' " + shellQuote(HEADMOTION_GUI) + " --head " +
                                shellQuote(HEADMOTION_FALLBACK_HEAD) + " --jaw-morph frown --motion gt=" + shellQuote(dir.file("good.csv")) +
                                " --size 1280x720 --frames 3");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("no morph target named 'frown' (--jaw-morph); the targets are: jawOpen, eyeBlink_L, eyeBlink_R"), std::string::npos)
        << r.err;
}

// No microphone: a named input device that is not there (the same path as a machine without any
// input: PortAudio opens, the device does not). One line on stderr and in the window names the
// problem, and the viewer goes on with the experiment offline: it plays and saves its picture.
TEST(Gui, LiveWithoutTheInputDeviceSaysWhyAndStaysOffline) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    writeExperiment(dir);
    const CommandResult r = runGui("--experiment " + shellQuote(dir.file("exp")) + " --live --input-device no-such-microphone-here --seconds 1 " +
                                   "--screenshot " + shellQuote(dir.file("offline.png")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // The device is not there, or PortAudio itself did not start: either is named.
    const std::size_t at = r.err.find("headmotion-gui: microphone: ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
    EXPECT_TRUE(line == "headmotion-gui: microphone: no input device named 'no-such-microphone-here'; the viewer stays offline" ||
                line.rfind("headmotion-gui: microphone: PortAudio: ", 0) == 0)
        << line;
    EXPECT_EQ(r.err.find("live: "), std::string::npos) << r.err;  // nothing started
    double start = 0, end = 0;
    EXPECT_GT(playhead(r.out, start, end) - start, 0.3) << r.out;  // the offline take played on
    EXPECT_EQ(viewports(r.out).size(), 3u) << r.out;                // its three heads
    EXPECT_EQ(r.out.find("live: "), std::string::npos) << r.out;
}

// --live-from: a file through the live path in real time, recorded as a take. The take's motion
// CSVs are byte for byte what `headmotion predict` writes on the same WAV (every system, with and
// without the post-filter), its WAV holds the file's samples, and every motion frame on screen
// drew predict's pose of the frame its reported lag points to (within one frame); evaluate,
// render and the viewer take the recording. A quick experiment on a 30 s synthetic take gives
// the models.
TEST(Gui, Slow_LiveFromAFileRecordsWhatPredictGivesDelayedByTheReportedLag) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    const std::string cli = shellQuote(HEADMOTION_CLI);
    ASSERT_EQ(run(cli + " synth --minutes 0.5 --voice builtin --out " + shellQuote(dir.file("corpus"))).exitCode, 0);
    writeFile(dir.file("small.json"), "{\"quick_epochs\": 1, \"threads\": 2, \"cccae\": {\"encoder_hidden\": [32]}, \"regression\": {\"hidden\": [32], "
                                      "\"pretrain_frames\": 512}, \"postfilter\": {\"hidden\": [16, 8]}, \"metrics\": {\"bootstrap\": 50}}\n");
    const CommandResult exp = run(cli + " experiment --take " + shellQuote(dir.file("corpus/take_000.wav")) + ":" +
                                  shellQuote(dir.file("corpus/take_000.bvh")) + " --quick --config " + shellQuote(dir.file("small.json")) +
                                  " --out " + shellQuote(dir.file("exp")));
    ASSERT_EQ(exp.exitCode, 0) << exp.err;
    // 3 s of the take's speech, at its 16 kHz.
    Signal take = readAudio(dir.file("corpus/take_000.wav")), piece;
    piece.rate = take.rate;
    piece.samples.assign(take.samples.begin() + 2 * take.rate, take.samples.begin() + 5 * take.rate);
    writeWav(dir.file("a.wav"), piece);

    const CommandResult live = runGui("--experiment " + shellQuote(dir.file("exp")) + " --live-from " + shellQuote(dir.file("a.wav")) +
                                      " --live-postfilter --record " + shellQuote(dir.file("rec")) + " --seconds 4.5 --size 800x600");
    ASSERT_EQ(live.exitCode, 0) << live.err;
    EXPECT_NE(live.err.find("live: take saved into " + dir.file("rec")), std::string::npos) << live.err;
    EXPECT_NE(live.out.find(", 300 motion frames ("), std::string::npos) << live.out;  // 3 s, flushed at the end

    EXPECT_EQ(readAudio(dir.file("rec/audio.wav")).samples, readAudio(dir.file("a.wav")).samples);
    std::map<std::string, std::vector<std::vector<double>>> predicted;
    for (const std::string system : {"mfcc", "cccae"})
        for (const bool pf : {false, true}) {
            const std::string id = system + (pf ? "_pf" : ""), out = dir.file("predict_" + id + ".csv");
            const CommandResult p = run(cli + " predict --models " + shellQuote(dir.file("exp/models")) + " --system " + system +
                                        (pf ? " --postfilter" : "") + " --audio " + shellQuote(dir.file("a.wav")) + " --out " + shellQuote(out));
            ASSERT_EQ(p.exitCode, 0) << p.err;
            EXPECT_EQ(readFile(dir.file("rec/" + id + ".csv")), readFile(out)) << id << ": the live take's motion is not predict's";
            std::istringstream in(readFile(out));
            std::string line;
            std::getline(in, line);
            while (std::getline(in, line)) {
                std::vector<double> row;
                std::istringstream cells(line);
                for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
                predicted[id].push_back(row);  // time, rx, ry, rz, speaking
            }
        }

    // frames.csv: present_s, frame, latency_s, lag_s, then rx, ry, rz per system as drawn.
    std::istringstream frames(readFile(dir.file("rec/frames.csv")));
    std::string header;
    std::getline(frames, header);
    ASSERT_EQ(header.rfind("present_s,frame,latency_s,lag_s,mfcc_rx,mfcc_ry,mfcc_rz,cccae_rx,cccae_ry,cccae_rz,mfcc_pf_rx", 0), 0u) << header;
    std::size_t rows = 0, matched = 0;
    for (std::string line; std::getline(frames, line); ++rows) {
        std::vector<double> v;
        std::istringstream cells(line);
        for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
        ASSERT_EQ(v.size(), 16u) << line;
        const double present = v[0], latency = v[2], lag = v[3];
        EXPECT_GT(latency, 0.0) << line;
        EXPECT_GE(lag, 0.25) << line;  // the regression's 25 future frames at least
        EXPECT_LT(lag, 2.0) << line;
        // The frame the lag points to: the heads drew predict's pose of it, or of a neighbour.
        const long k = std::lround((present - lag) * 100.0);
        bool found = false;
        for (long f = std::max(0L, k - 1); f <= k + 1 && !found; ++f) {
            bool all = true;
            for (int s = 0; s < 2; ++s) {
                const auto& rowsOf = predicted[s == 0 ? "mfcc" : "cccae"];
                if (f >= long(rowsOf.size())) { all = false; break; }
                for (int c = 0; c < 3; ++c) all = all && std::abs(v[std::size_t(4 + 3 * s + c)] - rowsOf[std::size_t(f)][std::size_t(1 + c)]) < 1e-6;
            }
            found = all;
        }
        matched += found;
        EXPECT_TRUE(found) << "frame on screen at " << present << " s, lag " << lag << " s: not predict's pose of frame " << k << " +-1";
    }
    EXPECT_GE(rows, 30u);  // 3 s of new motion frames on screen (bursts of a few)
    EXPECT_EQ(matched, rows);

    // The take opens in the viewer, and evaluate and render accept it.
    const CommandResult view = runGui("--audio " + shellQuote(dir.file("rec/audio.wav")) + " --motion mfcc=" + shellQuote(dir.file("rec/mfcc.csv")) +
                                      " --motion cccae=" + shellQuote(dir.file("rec/cccae.csv")) + " --frames 3 --size 800x600 --screenshot " +
                                      shellQuote(dir.file("take.png")));
    EXPECT_EQ(view.exitCode, 0) << view.err;
    EXPECT_EQ(view.err.find("headmotion-gui: "), std::string::npos) << view.err;  // no error in the window
    EXPECT_EQ(viewports(view.out).size(), 2u) << view.out;
    const CommandResult eval = run(cli + " evaluate --reference " + shellQuote(dir.file("rec/mfcc.csv")) + " --audio " +
                                   shellQuote(dir.file("rec/audio.wav")) + " --system cccae=" + shellQuote(dir.file("rec/cccae.csv")) +
                                   " --out " + shellQuote(dir.file("eval")));
    EXPECT_EQ(eval.exitCode, 0) << eval.err;
    EXPECT_TRUE(fs::exists(dir.file("eval/table2.csv"))) << eval.err;
    const CommandResult render = run(cli + " render --motion mfcc=" + shellQuote(dir.file("rec/mfcc.csv")) + " --motion cccae_pf=" +
                                     shellQuote(dir.file("rec/cccae_pf.csv")) + " --audio " + shellQuote(dir.file("rec/audio.wav")) +
                                     " --start 1 --end 1.2 --out " + shellQuote(dir.file("frames/")));
    EXPECT_EQ(render.exitCode, 0) << render.err;
    EXPECT_TRUE(fs::exists(dir.file("frames/frame_00000.png"))) << render.err;
}
