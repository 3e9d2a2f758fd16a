// The playback keys as events (app/gui/key_events.h), without a window: what the GLFW key
// callback queues between two frames is all acted on in the next, so a tap shorter than a frame
// counts, and keys typed into a text field (ImGui's WantTextInput) do nothing.
#include <gtest/gtest.h>

#include <imgui.h>

#include "app_state.h"
#include "key_events.h"
#include "panels.h"

using namespace headmotion::gui;

namespace {

KeyEvent press(Key k, bool shift = false) { return {k, KeyAction::Press, shift}; }
KeyEvent release(Key k, bool shift = false) { return {k, KeyAction::Release, shift}; }

// A paused 20 s span at 2 s: the silent clock does not move while paused, so seeks are exact.
void pauseAt2(AppState& app) {
    app.clock = std::make_unique<SilentClock>(0.0, 20.0);
    app.clock->seek(2.0);
}

// One frame of the UI with an ImGui context but no window: handleKeys as main.cpp calls it.
struct ImGuiFrame {
    ImGuiFrame() { ImGui::CreateContext(); }
    ~ImGuiFrame() { ImGui::DestroyContext(); }
};

}  // namespace

TEST(KeyEvents, APressAndReleaseOfSpaceInsideOneFrameTogglesPlay) {
    ImGuiFrame imgui;
    AppState app;
    pauseAt2(app);
    KeyEvents keys;
    keys.push(press(Key::Space));
    keys.push(release(Key::Space));
    handleKeys(app, keys);
    EXPECT_TRUE(app.clock->playing());
    EXPECT_TRUE(keys.take().empty()) << "the frame drains the queue";
    // Two taps inside one frame: play, then pause again.
    keys.push(press(Key::Space));
    keys.push(release(Key::Space));
    keys.push(press(Key::Space));
    keys.push(release(Key::Space));
    handleKeys(app, keys);
    EXPECT_TRUE(app.clock->playing());
    handleKeys(app, keys);  // nothing queued: nothing changes
    EXPECT_TRUE(app.clock->playing());
    // Held down, Space does not repeat.
    keys.push(press(Key::Space));
    keys.push({Key::Space, KeyAction::Repeat, false});
    keys.push({Key::Space, KeyAction::Repeat, false});
    handleKeys(app, keys);
    EXPECT_FALSE(app.clock->playing());
}

TEST(KeyEvents, FiveRightTapsInOneFrameSeekFiveSeconds) {
    ImGuiFrame imgui;
    AppState app;
    pauseAt2(app);
    KeyEvents keys;
    for (int i = 0; i < 5; ++i) {
        keys.push(press(Key::Right));
        keys.push(release(Key::Right));
    }
    handleKeys(app, keys);
    EXPECT_DOUBLE_EQ(app.clock->time(), 7.0);
    // Shift: 5 s; Left goes back; a held arrow repeats.
    keys.push(press(Key::Left, true));
    keys.push(press(Key::Left));
    keys.push({Key::Left, KeyAction::Repeat, false});
    handleKeys(app, keys);
    EXPECT_DOUBLE_EQ(app.clock->time(), 0.0);
    keys.push(press(Key::Left));  // clamped to the span
    handleKeys(app, keys);
    EXPECT_DOUBLE_EQ(app.clock->time(), 0.0);
}

TEST(KeyEvents, LTogglesTheLoopOncePerPress) {
    ImGuiFrame imgui;
    AppState app;
    pauseAt2(app);
    app.loopFrom = 4.0, app.loopTo = 6.0;
    KeyEvents keys;
    keys.push(press(Key::L));
    keys.push({Key::L, KeyAction::Repeat, false});
    keys.push(release(Key::L));
    handleKeys(app, keys);
    EXPECT_TRUE(app.loop);
    EXPECT_DOUBLE_EQ(app.clock->time(), 4.0);  // outside the selection: it starts at the loop's start
    keys.push(press(Key::L));
    keys.push(release(Key::L));
    handleKeys(app, keys);
    EXPECT_FALSE(app.loop);
}

TEST(KeyEvents, KeysTypedIntoATextFieldDoNotSeekAndAreNotReplayedLater) {
    ImGuiFrame imgui;
    AppState app;
    pauseAt2(app);
    KeyEvents keys;
    ImGui::GetIO().WantTextInput = true;  // what NewFrame sets while a text field is active
    keys.push(press(Key::Right));
    keys.push(press(Key::Space));
    keys.push(press(Key::L));
    handleKeys(app, keys);
    EXPECT_DOUBLE_EQ(app.clock->time(), 2.0);
    EXPECT_FALSE(app.clock->playing());
    EXPECT_FALSE(app.loop);
    ImGui::GetIO().WantTextInput = false;
    handleKeys(app, keys);
    EXPECT_DOUBLE_EQ(app.clock->time(), 2.0);
}

TEST(KeyEvents, AStalledUiKeepsTheNewestEvents) {
    KeyEvents keys;
    for (std::size_t i = 0; i < KeyEvents::kMax + 10; ++i) keys.push(press(i < 10 ? Key::Left : Key::Right));
    const std::vector<KeyEvent> events = keys.take();
    ASSERT_EQ(events.size(), KeyEvents::kMax);
    for (const KeyEvent& e : events) EXPECT_EQ(e.key, Key::Right);
}

TEST(KeyEvents, HelpOpensAndClosesTheOverlayAndEscapeClosesIt) {
    ImGuiFrame imgui;
    AppState app;
    pauseAt2(app);
    KeyEvents keys;
    keys.push(press(Key::Help));
    keys.push(release(Key::Help));
    handleKeys(app, keys);
    EXPECT_TRUE(app.showHelp);
    keys.push(press(Key::Help));
    handleKeys(app, keys);
    EXPECT_FALSE(app.showHelp) << "a second press closes it";
    keys.push(press(Key::Help));
    keys.push(press(Key::Escape));
    handleKeys(app, keys);
    EXPECT_FALSE(app.showHelp);
    EXPECT_FALSE(app.clock->playing()) << "help keys do not play";
    // The overlay and --help list every key the window acts on.
    std::string listed;
    for (const InputHelp& h : inputHelp()) listed += std::string(h.input) + "\n";
    for (const char* key : {"Space", "Left / Right", "L", "F1, ?, H", "drag on the heads", "wheel"})
        EXPECT_NE(listed.find(key), std::string::npos) << key;
}

// An instant Return or Ctrl+A (pressed and released between two frames) reaches the text field:
// the release waits until the frame that saw the press has run; a key held over a frame is
// released at once.
TEST(KeyEvents, AReleaseOfAKeyPressedThisFrameWaitsForTheFrame) {
    constexpr int kReturn = 257, kCtrl = 341, kA = 65;
    HeldReleases r;
    r.pressed(kCtrl);
    r.pressed(kA);
    EXPECT_TRUE(r.hold({kA, 30, 2}));
    EXPECT_TRUE(r.hold({kCtrl, 37, 0}));
    const std::vector<HeldReleases::Release> after = r.frameDone();
    ASSERT_EQ(after.size(), 2u);
    EXPECT_EQ(after[0].key, kA);
    EXPECT_EQ(after[0].mods, 2) << "with the modifiers it was released with";
    EXPECT_EQ(after[1].key, kCtrl);
    // Held down over a frame: its release is not held.
    r.pressed(kReturn);
    EXPECT_TRUE(r.frameDone().empty());
    EXPECT_FALSE(r.hold({kReturn, 36, 0}));
    EXPECT_TRUE(r.frameDone().empty());
}
