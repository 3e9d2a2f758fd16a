// headmotion-gui under Xvfb: a tiny experiment folder made here (ground truth, two predictions,
// a WAV), N frames, a screenshot; the picture is not blank and every head's viewport drew.
// Bad input shows a message and the GUI goes on; a bad command line exits 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "headmotion/audio.h"
#include "test_support.h"
#include "video_writer.h"

using namespace headmotion;
using namespace headmotion::test;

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

void writeExperiment(const TempDir& dir) {
    std::filesystem::create_directories(dir.file("exp/predictions"));
    writeTrack(dir.file("exp/groundtruth_test.csv"), 1.0, 8.0, 0.25, 0.0);
    writeTrack(dir.file("exp/predictions/cccae_test.csv"), 1.0, 8.0, 0.2, 0.3);
    writeTrack(dir.file("exp/predictions/mfcc_test.csv"), 1.0, 8.0, 0.1, 1.5);
    writeTrack(dir.file("exp/predictions/mfcc_valid.csv"), 1.0, 8.0, 0.1, 1.5);  // another split: not shown
    Signal wav;
    wav.rate = 16000;
    for (int i = 0; i < 10 * wav.rate; ++i) {
        const double t = double(i) / wav.rate;
        wav.samples.push_back(float(0.4 * std::sin(2 * M_PI * 180 * t) * (0.5 + 0.5 * std::sin(2 * M_PI * 1.5 * t))));
    }
    writeWav(dir.file("take.wav"), wav);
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

    int width = 0, height = 0;
    const std::vector<uint8_t> rgba = render::readPng(png, width, height);
    ASSERT_EQ(width, 1280);
    ASSERT_EQ(height, 720);
    std::set<uint32_t> colours;
    for (std::size_t i = 0; i < rgba.size(); i += 4) colours.insert(uint32_t(rgba[i]) << 16 | uint32_t(rgba[i + 1]) << 8 | rgba[i + 2]);
    EXPECT_GT(colours.size(), 200u) << "the picture is (nearly) blank";

    for (const auto& h : heads) {
        ASSERT_GT(h.w, 20);
        ASSERT_GT(h.h, 20);
        ASSERT_LE(h.x + h.w, width);
        ASSERT_LE(h.y + h.h, height);
        // The background is the colour at the viewport's bottom-right corner; the head covers
        // a good part of the viewport in other colours.
        const std::size_t corner = (std::size_t(h.y + h.h - 3) * width + (h.x + h.w - 3)) * 4;
        long drawn = 0;
        for (int y = h.y; y < h.y + h.h; ++y)
            for (int x = h.x; x < h.x + h.w; ++x) {
                const std::size_t p = (std::size_t(y) * width + x) * 4;
                int d = 0;
                for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(rgba[p + c]) - int(rgba[corner + c])));
                drawn += d > 24;
            }
        EXPECT_GT(double(drawn) / (double(h.w) * h.h), 0.05) << h.name << " viewport has (almost) nothing drawn";
    }
}

TEST(Gui, BadExperimentShowsAMessageAndKeepsRunning) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
    TempDir dir;
    std::filesystem::create_directories(dir.file("empty"));
    const std::string png = dir.file("shot.png");
    const CommandResult r = runGui("--experiment " + shellQuote(dir.file("empty")) + " --frames 3 --screenshot " + shellQuote(png));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("groundtruth_test.csv"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not a finished experiment folder"), std::string::npos) << r.err;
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

TEST(Gui, BadCommandLineExitsTwo) {
    const CommandResult r = run(shellQuote(HEADMOTION_GUI) + " --frames x");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("--frames needs a number"), std::string::npos) << r.err;
    const CommandResult s = run(shellQuote(HEADMOTION_GUI) + " --screenshot a.png");
    EXPECT_EQ(s.exitCode, 2);
    EXPECT_NE(s.err.find("--screenshot needs --frames"), std::string::npos) << s.err;
}
