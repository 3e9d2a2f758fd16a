// The GUI's state without a window: what a dropped file does, an experiment run from the take
// box, and Cancel (no GL context is needed for any of it).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "app_state.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::gui;
using namespace headmotion::test;
namespace fs = std::filesystem;

namespace {

// Polls the job (as the window's frame loop does) until it is done or `seconds` pass.
bool waitForExperiment(AppState& app, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (app.experiment.status().running) {
        if (std::chrono::steady_clock::now() > until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    app.update();
    return true;
}

bool anyTemporary(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    return false;
}

}  // namespace

TEST(AppState, DroppedFilesFillTheTakeRunItOpenAFolderAndAddAHead) {
    TempDir dir;
    const CommandResult s = runCli("synth --minutes 1 --seed 3 --voice builtin --out " + shellQuote(dir.file("c")));
    ASSERT_EQ(s.exitCode, 0) << s.err;
    const std::string wav = dir.file("c/take_000.wav"), bvh = dir.file("c/take_000.bvh");

    AppState app;
    app.dropped(wav);
    app.dropped(bvh);
    EXPECT_EQ(app.take.audio, wav);
    EXPECT_EQ(app.take.motion, bvh);
    app.dropped(dir.file("notes.txt"));
    ASSERT_FALSE(app.errors.empty());
    EXPECT_NE(app.errors.back().find("notes.txt: not an audio file, a BVH"), std::string::npos) << app.errors.back();

    // The take box runs the experiment in the background; when it is done the window opens it.
    // Small nets and one epoch: the run's length is not what is tested.
    writeFile(dir.file("small.json"),
              "{\"quick_epochs\": 1, \"cccae\": {\"encoder_hidden\": [32]}, \"regression\": {\"hidden\": [32], "
              "\"pretrain_frames\": 512}, \"postfilter\": {\"hidden\": [16, 8]}, \"metrics\": {\"bootstrap\": 50}}\n");
    app.take.configPath = dir.file("small.json");
    app.take.quick = true;
    app.take.outDir = dir.file("exp");
    app.runExperiment();
    EXPECT_TRUE(app.experiment.status().running);
    app.runExperiment();  // a second one while the first runs is refused, with a message
    EXPECT_NE(app.errors.back().find("already running"), std::string::npos) << app.errors.back();
    ASSERT_TRUE(waitForExperiment(app, 600)) << "the quick experiment did not finish in 10 minutes";
    ASSERT_EQ(app.session.systems.size(), 7u) << (app.errors.empty() ? "" : app.errors.back());
    EXPECT_EQ(app.session.systems[0].clip.name, "groundtruth");

    // A dropped motion CSV is one more head; a dropped experiment folder replaces the session.
    app.dropped(dir.file("exp/predictions/cccae_test.csv"));
    EXPECT_EQ(app.session.systems.size(), 8u);
    EXPECT_EQ(app.session.systems.back().clip.name, "cccae_test");
    app.dropped(dir.file("exp"));
    EXPECT_EQ(app.session.systems.size(), 7u);
}

TEST(AppState, CancelStopsTheRunAndLeavesNothingBehind) {
    TempDir dir;
    const CommandResult s = runCli("synth --minutes 1 --seed 4 --voice builtin --out " + shellQuote(dir.file("c")));
    ASSERT_EQ(s.exitCode, 0) << s.err;
    AppState app;
    app.take.audio = dir.file("c/take_000.wav");
    app.take.motion = dir.file("c/take_000.bvh");
    app.take.outDir = dir.file("exp");  // the full (not --quick) run: minutes, so Cancel comes first
    app.runExperiment();
    ASSERT_TRUE(app.experiment.status().running);
    // Cancel once training has started (the stage line says so).
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (app.experiment.status().running && app.experiment.status().stage.find("[3/") == std::string::npos &&
           std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    app.experiment.cancel();
    ASSERT_TRUE(waitForExperiment(app, 60)) << "Cancel did not stop the run within a minute";
    ASSERT_FALSE(app.errors.empty());
    EXPECT_NE(app.errors.back().find("cancel"), std::string::npos) << app.errors.back();
    EXPECT_TRUE(app.session.systems.empty());
    EXPECT_FALSE(fs::exists(dir.file("exp"))) << "a cancelled run left its output folder";
    EXPECT_FALSE(anyTemporary(dir.path())) << "a cancelled run left a temporary folder";
}

// Auto multisampling keeps 4x while the frames keep up, drops it for the rest of a playback
// once a block of them comes slower than the frame rate asked for, and is 4x again paused.
TEST(MsaaPolicy, AutoDropsFourTimesOnlyForAPlaybackThatFallsBehind) {
    EXPECT_EQ(MsaaPolicy(0).samples(false), 0);
    EXPECT_EQ(MsaaPolicy(4).samples(true), 4);
    const int frames = MsaaPolicy::kWarmUpFrames + MsaaPolicy::kWindowFrames;

    MsaaPolicy fast(-1, 30.0);
    for (int i = 0; i < 5 * frames; ++i) fast.frameDone(1.0 / 40, true);
    EXPECT_EQ(fast.samples(true), 4) << "40 frames/s is above 30";

    MsaaPolicy slow(-1, 30.0);
    for (int i = 0; i < frames - 1; ++i) slow.frameDone(1.0 / 20, true);
    EXPECT_EQ(slow.samples(true), 4) << "decided before a whole block was measured";
    slow.frameDone(1.0 / 20, true);
    EXPECT_EQ(slow.samples(true), 0);
    EXPECT_EQ(slow.samples(false), 4) << "a paused picture is drawn with 4x";
    for (int i = 0; i < 5 * frames; ++i) slow.frameDone(1.0 / 90, true);
    EXPECT_EQ(slow.samples(true), 0) << "fast single-sampled frames must not bring 4x back mid-playback";
    slow.frameDone(0.5, false);
    EXPECT_EQ(slow.samples(true), 4) << "the next playback starts with 4x";

    // The warm-up frames (shader compiles) do not count; a later slow block still drops it.
    MsaaPolicy later(-1, 30.0);
    for (int i = 0; i < MsaaPolicy::kWarmUpFrames; ++i) later.frameDone(1.0, true);
    for (int i = 0; i < 3 * MsaaPolicy::kWindowFrames; ++i) later.frameDone(1.0 / 40, true);
    EXPECT_EQ(later.samples(true), 4);
    for (int i = 0; i < MsaaPolicy::kWindowFrames; ++i) later.frameDone(1.0 / 25, true);
    EXPECT_EQ(later.samples(true), 0);
}
