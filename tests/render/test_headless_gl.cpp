// The headless GL paths (headless_gl.h): `--gl egl` and `--gl osmesa` draw the same frames within
// a tolerance (and both the golden images: tests/render/test_render.cpp), auto takes EGL only for
// a hardware renderer, and the errors: `--gl egl` on a
// machine whose EGL has no vendor is one line and exit 2, an unknown --gl is a usage error.
#include <gtest/gtest.h>
#include "build_paths.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "anti_aliasing.h"
#include "headless_gl.h"
#include "headmotion/audio.h"
#include "render_test_util.h"
#include "video_writer.h"

using namespace headmotion;
using namespace headmotion::test;
namespace fs = std::filesystem;

namespace {

// The frames of both paths may differ by this much (0..255 per channel): on llvmpipe both run
// the same rasteriser into the same FBOs, so they are identical today; the margin is for a
// driver that rounds a blend or a resolve differently, far below what a wrong picture moves.
constexpr int kMaxChannelDifference = 2;
constexpr double kMaxMeanDifference = 0.05;

const char* kNoVendor = "env __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent ";

// A 1 s take: audio and four heads turning at different speeds.
std::string renderArgs(const TempDir& dir) {
    Signal s;
    s.rate = 16000;
    s.channels = 1;
    s.samples.assign(16000, 0.0f);
    for (std::size_t i = 0; i < s.samples.size(); ++i) s.samples[i] = 0.2f * float(std::sin(2 * M_PI * 150.0 * double(i) / s.rate));
    writeWav(dir.file("a.wav"), s);
    std::string args = " --head " + shellQuote(fallbackHeadPath()) + " --audio " + shellQuote(dir.file("a.wav"));
    for (int h = 0; h < 4; ++h) {
        std::ostringstream m;
        m << "time,rx,ry,rz\n";
        for (int i = 0; i <= 100; ++i) {
            const double t = i / 100.0;
            m << t << "," << 0.2 * std::sin((h + 1) * t) << "," << 0.4 * std::sin(2.0 * (h + 1) * t) << "," << 0.05 * h << "\n";
        }
        const std::string path = dir.file("m" + std::to_string(h) + ".csv");
        writeFile(path, m.str());
        args += " --motion h" + std::to_string(h) + "=" + shellQuote(path);
    }
    return args + " --size 320x180 --fps 5";
}

}  // namespace

TEST(HeadlessGl, EglAndOsMesaDrawTheSameFrames) {
    if (!eglVendorInstalled()) GTEST_SKIP() << "no EGL vendor (apt-get install libegl-mesa0)";
    TempDir dir;
    const std::string args = renderArgs(dir);
    for (const char* aa : {"auto", "msaa4"}) {
        const std::string egl = dir.file(std::string("egl_") + aa), osmesa = dir.file(std::string("osmesa_") + aa);
        const CommandResult a = runCli("render" + args + " --aa " + aa + " --gl egl --out " + shellQuote(egl));
        ASSERT_EQ(a.exitCode, 0) << a.err;
        EXPECT_NE(a.err.find("render: GL: EGL ("), std::string::npos) << a.err;
        const CommandResult b = runCli("render" + args + " --aa " + aa + " --gl osmesa --out " + shellQuote(osmesa));
        ASSERT_EQ(b.exitCode, 0) << b.err;
        EXPECT_NE(b.err.find("render: GL: OSMesa ("), std::string::npos) << b.err;
        int frames = 0;
        for (int k = 0; k < 5; ++k) {
            char name[32];
            std::snprintf(name, sizeof name, "/frame_%05d.png", k);
            int w = 0, h = 0, w2 = 0, h2 = 0;
            const std::vector<uint8_t> x = render::readPng(egl + name, w, h), y = render::readPng(osmesa + name, w2, h2);
            ASSERT_EQ(w, 320) << egl << name;
            ASSERT_EQ(w2, w);
            ASSERT_EQ(h2, h);
            ASSERT_EQ(x.size(), y.size());
            EXPECT_GT(foregroundFraction(x, 0, 0, w, h, w), 0.05) << "a head is drawn, " << egl << name;
            int maxDiff = 0;
            double sum = 0;
            for (std::size_t i = 0; i < x.size(); ++i) {
                if (i % 4 == 3) continue;
                const int d = std::abs(int(x[i]) - int(y[i]));
                maxDiff = std::max(maxDiff, d);
                sum += d;
            }
            const double mean = sum / (double(x.size()) * 3.0 / 4.0);
            EXPECT_LE(maxDiff, kMaxChannelDifference) << aa << name;
            EXPECT_LE(mean, kMaxMeanDifference) << aa << name;
            ++frames;
        }
        EXPECT_EQ(frames, 5);
    }
}

TEST(HeadlessGl, AutoTakesEglOnlyForAHardwareRenderer) {
    if (!eglVendorInstalled()) GTEST_SKIP() << "no EGL vendor (apt-get install libegl-mesa0)";
    std::string eglRenderer;
    {
        render::HeadlessGl egl(render::GlChoice::kEgl);
        EXPECT_EQ(egl.path(), render::GlChoice::kEgl);
        eglRenderer = egl.renderer();
        EXPECT_FALSE(eglRenderer.empty());
        EXPECT_EQ(egl.description().rfind("EGL (" + eglRenderer, 0), 0u) << egl.description();
    }
    {
        render::HeadlessGl osmesa(render::GlChoice::kOsMesa);  // after EGL in the same process: the table is reloaded
        EXPECT_EQ(osmesa.path(), render::GlChoice::kOsMesa);
        EXPECT_TRUE(render::isSoftwareRenderer(osmesa.renderer())) << osmesa.renderer();
    }
    render::HeadlessGl automatic(render::GlChoice::kAuto);
    EXPECT_EQ(automatic.path(), render::isSoftwareRenderer(eglRenderer) ? render::GlChoice::kOsMesa : render::GlChoice::kEgl)
        << automatic.description();
    if (automatic.path() == render::GlChoice::kOsMesa) {
        EXPECT_NE(automatic.description().find("auto: EGL's renderer is software"), std::string::npos) << automatic.description();
    }
}

TEST(HeadlessGl, EglWithoutAVendorIsOneLineAndExit2) {
    TempDir dir;
    const std::string args = renderArgs(dir);
    const CommandResult r = run(kNoVendor + std::string(HEADMOTION_CLI) + " render" + args + " --gl egl --out " + shellQuote(dir.file("frames")));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(r.err.rfind("error: --gl egl: EGL: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("frames")));
    // auto falls back to OSMesa and says why.
    const CommandResult a = run(kNoVendor + std::string(HEADMOTION_CLI) + " render" + args + " --gl auto --out " + shellQuote(dir.file("auto")));
    ASSERT_EQ(a.exitCode, 0) << a.err;
    EXPECT_NE(a.err.find("render: GL: OSMesa ("), std::string::npos) << a.err;
    EXPECT_NE(a.err.find("; auto: EGL: "), std::string::npos) << a.err;
    EXPECT_TRUE(fs::exists(dir.file("auto/frame_00000.png")));
}

TEST(HeadlessGl, UnknownGlIsAUsageError) {
    TempDir dir;
    // Options are judged before any file: the missing files here are never read.
    const std::string missing = shellQuote(dir.file("missing"));
    for (const std::string& cmd : {"render --audio " + missing + " --motion a=" + missing + " --out " + shellQuote(dir.file("v.mp4")),
                                   "mushra --experiment " + missing + " --out " + shellQuote(dir.file("stim")),
                                   "screenshot --experiment " + missing + " --out " + shellQuote(dir.file("s.png"))}) {
        const CommandResult r = runCli(cmd + " --gl foo");
        EXPECT_EQ(r.exitCode, 1) << cmd << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("--gl is auto, egl or osmesa, not 'foo'"), std::string::npos) << r.err;
    }
}
