// ClipRenderer, the frame loop of `headmotion render` and `headmotion mushra`: how many frames
// a stretch gives, that frame k shows each head's pose at t0 + k / fps and the jaw of the
// take's frame round(t0 * fps) + k (against heads drawn directly with HeadRenderer), the grid
// and its labels, the MP4 with the stretch's audio, cutting that audio, the box-only loop
// against the whole-frame one, and the yuv420p conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "clip_renderer.h"
#include "compose.h"
#include "osmesa_context.h"
#include "render_test_util.h"
#include "renderer.h"
#include "video_writer.h"

using namespace headmotion;
using namespace headmotion::render;
using namespace headmotion::test;

namespace {

constexpr int kSize = 96;

// 3 s at 100 Hz; the head yaws and pitches steadily, so every 0.1 s looks different.
MotionClip sweepingMotion(const std::string& name, float rate) {
    std::vector<double> times;
    Eigen::Matrix3Xd rotvecs(3, 301);
    for (int i = 0; i <= 300; ++i) {
        const double t = i / 100.0;
        times.push_back(t);
        rotvecs.col(i) << 0.2f * rate * float(t - 1.5), rate * float(t - 1.5), 0.0f;
    }
    return motionClip(name, times, rotvecs);
}

// One head filling a kSize square, drawn the plain way.
std::vector<uint8_t> drawDirectly(HeadRenderer& renderer, const HeadModel& model, const HeadPose& pose) {
    OffscreenTarget target(kSize, kSize, 4);
    HeadInstance head;
    head.viewport = {0, 0, kSize, kSize};
    head.camera = frameHead(model.bounds, 1.0f);
    head.pose = pose;
    head.clear = false;
    target.begin(head.background);
    renderer.draw({head}, kSize);
    return target.finish();
}

std::string frameFile(const std::string& dir, long k) {
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
    return dir + name;
}

}  // namespace

TEST(ClipRenderer, FrameCountOfAStretch) {
    EXPECT_EQ(clipFrames(1.2, 1.6, 10), 4);
    EXPECT_EQ(clipFrames(0.0, 68.83, 25), 1721);  // rounded, not cut
    EXPECT_EQ(clipFrames(2.0, 2.001, 25), 1);     // never none
    EXPECT_TRUE(isVideoFile("a/B.MP4"));
    EXPECT_FALSE(isVideoFile("a/frames"));
}

TEST(ClipRenderer, FrameKShowsThePoseAtT0PlusKOverFpsAndItsJawFrame) {
    OsMesaContext gl;
    const HeadModel model = loadHeadModel(fallbackHeadPath());
    ClipSettings settings;
    settings.width = settings.height = kSize;
    settings.fps = 10;
    settings.labels = false;
    settings.progressEvery = 3;
    settings.aa = AntiAliasing::kMsaa;  // as drawDirectly draws
    ClipRenderer clips(model, settings);

    std::vector<float> jaw(30);
    for (std::size_t j = 0; j < jaw.size(); ++j) jaw[j] = 0.03f * float(j);  // the take's frames 12..15: 0.36..0.45
    Clip clip;
    clip.heads = {sweepingMotion("gt", 0.8f)};
    clip.jaw = &jaw;
    clip.t0 = 1.2;
    clip.t1 = 1.6;
    TempDir dir;
    const std::string out = dir.file("frames");
    std::vector<long> calls;
    const ClipStats stats = clips.render(clip, out, [&](const ClipProgress& p) {
        EXPECT_EQ(p.frames, 4);
        calls.push_back(p.frame);
    });
    EXPECT_EQ(stats.frames, 4);
    EXPECT_FALSE(stats.video);
    EXPECT_EQ(calls, (std::vector<long>{3, 4}));
    EXPECT_FALSE(fileExists(frameFile(out, 4)));

    HeadRenderer direct(model, shaderDirectory());
    for (long k = 0; k < 4; ++k) {
        int w = 0, h = 0;
        ASSERT_TRUE(fileExists(frameFile(out, k))) << k;
        const std::vector<uint8_t> frame = readPng(frameFile(out, k), w, h);
        ASSERT_EQ(w, kSize);
        const double t = clip.t0 + double(k) / 10.0;
        const std::vector<uint8_t> expected = drawDirectly(direct, model, {clip.heads[0].sample(t), jaw[std::size_t(12 + k)]});
        EXPECT_TRUE(frame == expected) << "frame " << k << " is not the pose at " << t << " s: mean difference "
                                       << compareImages(frame, expected, 0).meanAbs;
        // The test can tell: the pose at k / fps (t0 forgotten), or the jaw of frame k, look different.
        EXPECT_GT(compareImages(frame, drawDirectly(direct, model, {clip.heads[0].sample(double(k) / 10.0), jaw[std::size_t(12 + k)]}), 0).meanAbs, 1.0);
        EXPECT_GT(compareImages(frame, drawDirectly(direct, model, {clip.heads[0].sample(t), jaw[std::size_t(k)]}), 0).fractionOver, 0.0);
    }
}

TEST(ClipRenderer, GridOfLabelledHeadsAndAnMp4WithTheStretchsAudio) {
    OsMesaContext gl;
    ClipSettings settings;
    settings.width = 192;
    settings.height = 96;
    settings.fps = 25;
    settings.resolveBoxes = true;
    ClipRenderer clips(loadHeadModel(fallbackHeadPath()), settings);
    Signal audio;
    audio.rate = 16000;
    audio.channels = 1;
    audio.samples.assign(3 * 16000, 0.0f);
    Clip clip;
    clip.heads = {sweepingMotion("gt", 0.5f), sweepingMotion("cccae", -0.5f)};
    clip.audio = &audio;
    clip.t0 = 0.4;
    clip.t1 = 0.8;
    TempDir dir;

    // The two cells, each labelled: the label's white pixels sit in its top-left corner.
    clips.render(clip, dir.file("frames"));
    int w = 0, h = 0;
    const std::vector<uint8_t> rgba = readPng(frameFile(dir.file("frames"), 0), w, h);
    const std::vector<Viewport> cells = gridLayout(2, w, h);
    ASSERT_EQ(cells.size(), 2u);
    for (const Viewport& c : cells) {
        int white = 0;
        for (int y = c.y; y < c.y + 20; ++y)
            for (int x = c.x; x < c.x + 40; ++x) {
                const uint8_t* p = &rgba[(std::size_t(y) * w + x) * 4];
                white += p[0] == 245 && p[1] == 245 && p[2] == 245;
            }
        EXPECT_GT(white, 10) << "no label in the cell at x " << c.x;
    }

    const ClipStats s = clips.render(clip, dir.file("clip.mp4"));
    EXPECT_TRUE(s.video);
    EXPECT_EQ(s.frames, 10);
    EXPECT_EQ(s.encoder.frames, 10);
    EXPECT_TRUE(fileExists(dir.file("clip.mp4")));
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// resolveBoxes reads back and converts only the heads' boxes and keeps the rest from frame to
// frame: its PNG frames and its MP4 must be exactly those of the whole-frame loop.
TEST(ClipRenderer, BoxesGiveTheSameFramesAndVideoAsTheWholeFrame) {
    OsMesaContext gl;
    Signal audio;
    audio.rate = 16000;
    audio.channels = 1;
    audio.samples.assign(3 * 16000, 0.0f);
    for (std::size_t i = 0; i < audio.samples.size(); ++i) audio.samples[i] = 0.3f * float(std::sin(0.05 * double(i)));
    Clip clip;
    clip.heads = {sweepingMotion("gt", 0.8f), sweepingMotion("mfcc", -0.6f), sweepingMotion("ae", 0.3f), sweepingMotion("cccae", -1.0f)};
    clip.audio = &audio;
    clip.t0 = 0.2;
    clip.t1 = 1.0;
    TempDir dir;
    for (const bool boxes : {false, true}) {
        ClipSettings settings;
        settings.width = 320;
        settings.height = 180;
        settings.resolveBoxes = boxes;
        ClipRenderer clips(loadHeadModel(fallbackHeadPath()), settings);
        const std::string name = boxes ? "boxes" : "whole";
        clips.render(clip, dir.file(name));
        clips.render(clip, dir.file(name + ".mp4"));
    }
    for (long k = 0; k < clipFrames(clip.t0, clip.t1, 25); ++k) {
        int w = 0, h = 0;
        EXPECT_EQ(readPng(frameFile(dir.file("boxes"), k), w, h), readPng(frameFile(dir.file("whole"), k), w, h)) << "frame " << k;
    }
    EXPECT_EQ(readFile(dir.file("boxes.mp4")), readFile(dir.file("whole.mp4")));
}

// The yuv420p conversion: BT.601's limited range, and a frame converted in pieces equals it
// converted whole.
TEST(VideoWriter, Yuv420IsBt601LimitedRangeAndPiecesAddUp) {
    const int w = 8, h = 4;
    std::vector<uint8_t> rgba(std::size_t(w) * h * 4, 255);
    for (int x = 0; x < w; ++x)
        for (int y = 0; y < h; ++y) {
            uint8_t* p = &rgba[(std::size_t(y) * w + x) * 4];
            p[0] = p[1] = p[2] = x < 2 ? 0 : x < 4 ? 255 : uint8_t(37 * x + 11 * y);
            if (x >= 6) p[0] = 255, p[1] = 0, p[2] = 0;  // red
        }
    std::vector<uint8_t> y0(w * h), u0(w * h / 4), v0(w * h / 4), y1(w * h), u1(w * h / 4), v1(w * h / 4);
    rgbaToYuv420(rgba.data(), w, 0, 0, w, h, y0.data(), w, u0.data(), v0.data(), w / 2);
    EXPECT_EQ(y0[0], 16);
    EXPECT_EQ(y0[2], 235);
    EXPECT_EQ(u0[0], 128);
    EXPECT_EQ(v0[1], 128);
    EXPECT_NEAR(y0[6], 82, 1);   // red: Y 81.5, Cb 90, Cr 240
    EXPECT_NEAR(u0[3], 90, 1);
    EXPECT_NEAR(v0[3], 240, 1);
    rgbaToYuv420(rgba.data(), w, 0, 0, 4, 2, y1.data(), w, u1.data(), v1.data(), w / 2);
    rgbaToYuv420(rgba.data(), w, 4, 0, 8, 2, y1.data(), w, u1.data(), v1.data(), w / 2);
    rgbaToYuv420(rgba.data(), w, 0, 2, 8, 4, y1.data(), w, u1.data(), v1.data(), w / 2);
    EXPECT_EQ(y0, y1);
    EXPECT_EQ(u0, u1);
    EXPECT_EQ(v0, v1);
}

TEST(ClipRenderer, AudioPartIsTheStretchZeroPaddedPastTheEnd) {
    Signal s;
    s.rate = 100;
    s.channels = 2;
    for (int i = 0; i < 150; ++i) s.samples.insert(s.samples.end(), {float(i), -float(i)});
    const Signal mid = audioPart(s, 0.5, 1.0);
    EXPECT_EQ(mid.rate, 100);
    EXPECT_EQ(mid.channels, 2);
    ASSERT_EQ(mid.frames(), 50u);
    EXPECT_EQ(mid.samples[0], 50.0f);
    EXPECT_EQ(mid.samples[1], -50.0f);
    EXPECT_EQ(mid.samples[98], 99.0f);
    const Signal tail = audioPart(s, 1.2, 1.8);
    ASSERT_EQ(tail.frames(), 60u);
    EXPECT_EQ(tail.samples[2 * 29], 149.0f);
    EXPECT_EQ(tail.samples[2 * 30], 0.0f);
    EXPECT_EQ(tail.samples.back(), 0.0f);
}
