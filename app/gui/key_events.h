// Key presses queued as events between the window system's key callback and the UI's next frame.
// Dear ImGui 1.86 has no input queue: polling IsKeyPressed once a frame misses a key pressed and
// released inside that frame (a quick Space tap did not pause; 5 quick Right taps seeked 4 s).
// No GLFW here: main.cpp translates GLFW's keys, so the queue and what the keys do are testable
// without a window (tests/gui/test_key_events.cpp).
#pragma once
#include <cstddef>
#include <vector>

namespace headmotion::gui {

struct AppState;

enum class Key { Space, Left, Right, L, Help, Escape };
enum class KeyAction { Press, Repeat, Release };  // Repeat: held down (the window system's auto-repeat)

struct KeyEvent {
    Key key;
    KeyAction action;
    bool shift = false;
};

// Filled by the key callback and drained once a frame, on the same (window) thread: GLFW calls
// its callbacks from glfwPollEvents.
class KeyEvents {
public:
    void push(const KeyEvent& e);
    std::vector<KeyEvent> take();  // the events since the last take, oldest first
    static constexpr std::size_t kMax = 256;  // a stalled UI keeps the newest kMax

private:
    std::vector<KeyEvent> queue_;
};

// Dear ImGui 1.86 reads each key's state once a frame, so a key pressed and released between two
// frames never reaches a text field (an instant Return, Ctrl+A). The window's key callback
// forwards presses at once and holds back the release of a key pressed since the last frame
// until that frame has run; releases of keys held longer pass straight through.
class HeldReleases {
public:
    struct Release {
        int key, scancode, mods;
    };
    void pressed(int key);
    // True when the release is held (forward it from frameDone), false to forward it now.
    bool hold(const Release& r);
    // At the end of a frame: the releases held during it, oldest first; a new frame starts.
    std::vector<Release> frameDone();

private:
    std::vector<int> pressedThisFrame_;
    std::vector<Release> held_;
};

// Every press acts, however short: Space plays or pauses, Left/Right seek 1 s (5 s with Shift;
// held down they repeat), L toggles looping the selection, Help (F1, ?, H) shows or hides the
// help overlay, Escape hides it. Releases do nothing.
void applyKeys(AppState& app, const std::vector<KeyEvent>& events);

// Every key and mouse action of the window, {what to press, what it does}: the help overlay and
// `headmotion-gui --help` list these.
struct InputHelp {
    const char* input;
    const char* action;
};
const std::vector<InputHelp>& inputHelp();

}  // namespace headmotion::gui
