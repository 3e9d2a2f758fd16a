// The eyes: the seeded blink schedule (rate, durations, the same blinks for the same seed and
// any stretch of a take), the ICT head's blink morphs found by name, the iris and pupil the
// renderer paints on a bare eye white (pixels at the projected pupil), and that clips of the
// same take rendered one after another blink at the same frames.
#include <gtest/gtest.h>

#include <cstdio>

#include "assets.h"
#include "blinks.h"
#include "clip_renderer.h"
#include "osmesa_context.h"
#include "render_test_util.h"
#include "renderer.h"
#include "video_writer.h"

using namespace headmotion;
using namespace headmotion::render;
using namespace headmotion::test;

namespace {

// Points on the eyeballs of `model` (model space at rest): `angle` radians from the front of
// each eye white's ball, turned towards +X.
std::vector<glm::vec3> eyePoints(const HeadModel& model, float angle) {
    std::vector<glm::vec3> points;
    for (const Mesh& mesh : model.meshes)
        for (const Primitive& p : mesh.primitives)
            if (isEyeWhite(model, p.material)) {
                const EyeShape eye = eyeShape(p);
                points.push_back(eye.centre[0] + eye.radius * glm::vec3(std::sin(angle), 0.0f, std::cos(angle)));
            }
    return points;
}

float luminance(const std::vector<uint8_t>& rgba, int width, glm::vec2 at) {
    const uint8_t* p = &rgba[(std::size_t(std::lround(at.y)) * std::size_t(width) + std::size_t(std::lround(at.x))) * 4];
    return 0.3f * p[0] + 0.59f * p[1] + 0.11f * p[2];
}

}  // namespace

TEST(Blinks, SeededScheduleAtANaturalRate) {
    const BlinkSchedule a(BlinkOptions{}, 600.0), b(BlinkOptions{}, 600.0);
    ASSERT_EQ(a.blinks().size(), b.blinks().size());
    for (std::size_t i = 0; i < a.blinks().size(); ++i) EXPECT_EQ(a.blinks()[i].start, b.blinks()[i].start);
    const double perMinute = double(a.blinks().size()) / 10.0;
    EXPECT_GE(perMinute, 15.0);
    EXPECT_LE(perMinute, 20.0);
    for (std::size_t i = 0; i < a.blinks().size(); ++i) {
        EXPECT_GE(a.blinks()[i].seconds, 0.10);
        EXPECT_LE(a.blinks()[i].seconds, 0.15);
        if (i) {
            EXPECT_GE(a.blinks()[i].start - (a.blinks()[i - 1].start + a.blinks()[i - 1].seconds), 0.8 - 1e-9);
        }
    }
    // A shorter take is a prefix of a longer one: a segment blinks as the whole take does.
    const BlinkSchedule shorter(BlinkOptions{}, 60.0);
    ASSERT_FALSE(shorter.blinks().empty());
    for (std::size_t i = 0; i < shorter.blinks().size(); ++i) EXPECT_EQ(shorter.blinks()[i].start, a.blinks()[i].start);
    BlinkOptions other;
    other.seed = 7;
    EXPECT_NE(BlinkSchedule(other, 60.0).blinks().front().start, shorter.blinks().front().start);
    BlinkOptions off;
    off.enabled = false;
    EXPECT_TRUE(BlinkSchedule(off, 600.0).blinks().empty());
}

TEST(Blinks, ClosureRisesToShutAndFallsBackWithinEachBlink) {
    const BlinkSchedule s(BlinkOptions{}, 30.0);
    const Blink b = s.blinks().front();
    EXPECT_EQ(s.closure(b.start - 0.01), 0.0f);
    EXPECT_NEAR(s.closure(b.start + 0.4 * b.seconds), 1.0f, 1e-4);
    EXPECT_GT(s.closure(b.start + 0.2 * b.seconds), 0.2f);
    EXPECT_GT(s.closure(b.start + 0.7 * b.seconds), 0.2f);
    EXPECT_EQ(s.closure(b.start + b.seconds + 0.01), 0.0f);
    EXPECT_EQ(BlinkSchedule().closure(b.start + 0.4 * b.seconds), 0.0f);
}

TEST(Eyes, IctHeadBlinksByItsMorphsAndShowsAnIrisAndAPupil) {
    const std::string path = ictHeadPath();
    if (path.empty()) GTEST_SKIP() << "no ICT head in ../shared";
    const HeadModel model = loadHeadModel(path);
    EXPECT_EQ(blinkDescription(model), "blink: morph targets 'eyeBlink_L', 'eyeBlink_R'");
    const std::vector<glm::vec3> pupils = eyePoints(model, 0.0f), irises = eyePoints(model, 0.33f), whites = eyePoints(model, 0.7f);
    ASSERT_EQ(pupils.size(), 2u);

    OsMesaContext gl;
    HeadRenderer renderer(model, shaderDirectory());
    constexpr int kSide = 480;
    auto draw = [&](float blink) {
        OffscreenTarget target(kSide, kSide, 4);
        HeadInstance head;
        head.viewport = {0, 0, kSide, kSide};
        head.camera = frameHead(model.bounds, 1.0f);
        head.pose.blink = blink;
        target.begin(head.background);
        renderer.draw({head}, kSide);
        return std::make_pair(target.finish(), head.camera);
    };
    const auto [open, camera] = draw(0.0f);
    const auto closed = draw(1.0f).first;
    for (std::size_t e = 0; e < pupils.size(); ++e) {
        const glm::vec2 px = projectToPixels(camera, pupils[e], kSide, kSide);
        const float pupil = luminance(open, kSide, px), iris = luminance(open, kSide, projectToPixels(camera, irises[e], kSide, kSide)),
                    white = luminance(open, kSide, projectToPixels(camera, whites[e], kSide, kSide));
        // Open: a dark pupil in a brown iris in the white; shut: the lid's skin over the pupil.
        EXPECT_LT(pupil, 40.0f) << "eye " << e << " at " << px.x << "," << px.y;
        EXPECT_GT(iris, pupil + 20.0f) << "eye " << e;
        EXPECT_GT(white, iris + 40.0f) << "eye " << e;
        EXPECT_GT(luminance(closed, kSide, px), 90.0f) << "lid, eye " << e;
    }
}

TEST(Eyes, ClipsOfOneTakeBlinkAtTheSameFrames) {
    OsMesaContext gl;
    const HeadModel model = loadHeadModel(fallbackHeadPath());
    ASSERT_FALSE(model.blinkMorphs.empty()) << blinkDescription(model);
    ClipSettings settings;
    settings.width = settings.height = 128;
    settings.fps = 25;
    settings.labels = false;
    ClipRenderer clips(model, settings);
    const Blink first = BlinkSchedule(settings.blinks, 60.0).blinks().front();
    const MotionClip still = motionClip("still", {0.0, 60.0}, Eigen::Matrix3Xd::Zero(3, 2));
    Clip clip;
    clip.heads = {still};
    clip.t0 = std::max(0.0, first.start - 0.4);
    clip.t1 = first.start + 0.6;
    TempDir temp;
    const std::string dir = temp.path();
    clips.render(clip, dir + "/a");
    clips.render(clip, dir + "/b");  // another condition of the segment, rendered after the first
    const long frames = clipFrames(clip.t0, clip.t1, settings.fps);
    int w = 0, h = 0, blinking = 0;
    const std::vector<uint8_t> rest = readPng(dir + "/a/frame_00000.png", w, h);
    for (long k = 0; k < frames; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
        const std::vector<uint8_t> a = readPng(dir + "/a" + name, w, h), b = readPng(dir + "/b" + name, w, h);
        EXPECT_EQ(a, b) << "frame " << k;
        if (compareImages(a, rest, 24).fractionOver > 0.0) ++blinking;
    }
    EXPECT_GE(blinking, 1) << "no frame of the blink at " << first.start << " s differs from the open eyes";
    settings.blinks.enabled = false;
    ClipRenderer still2(model, settings);
    still2.render(clip, dir + "/off");
    for (long k = 0; k < frames; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
        EXPECT_EQ(readPng(dir + "/off" + name, w, h), rest) << "--blink off, frame " << k;
    }
}

// A frame without a measurement (valid 0 in the head-motion CSV) is interpolated across, not
// drawn as the zero rotation it reads as.
TEST(MotionClip, FramesWithoutAMeasurementAreInterpolatedAcross) {
    TempDir dir;
    writeFile(dir.file("m.csv"), "time,rx,ry,rz,valid\n0,0.2,0,0,1\n0.01,nan,nan,nan,0\n0.02,0.4,0,0,1\n");
    const MotionClip clip = readMotionClip("m", dir.file("m.csv"));
    ASSERT_EQ(clip.rows(), 3u);
    EXPECT_NEAR(clip.row(1).x, 0.3f, 1e-5f);
    EXPECT_EQ(clip.motion.valid, (FrameMask{1, 0, 1})) << "filled in for drawing, still unmeasured";
    EXPECT_NEAR(clip.sample(0.005).x, 0.25f, 1e-5f);
    EXPECT_NEAR(clip.end(), 0.03, 1e-12);
}
