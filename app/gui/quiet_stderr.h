// What the viewer's PortAudio streams (the output clock, the live capture) share: a quiet
// stderr around PortAudio's set-up and tear-down, and the one steady clock their times are on.
#pragma once
#include <chrono>

namespace headmotion::gui {

// While alive, the process's stderr goes to /dev/null: PortAudio's ALSA and JACK back-ends print
// hundreds of lines while probing devices that are not there (HEADMOTION_VERBOSE=1 keeps them).
// Only held around PortAudio's set-up and tear-down, on the window's thread.
class QuietStderr {
public:
    QuietStderr();
    ~QuietStderr();
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    int saved_ = -1;
};

// steady_clock in seconds (CLOCK_MONOTONIC here, the clock ALSA's and JACK's times are in).
inline double steadySeconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace headmotion::gui
