// Everything the GUI's panels read and change, in one place (owned by main, passed by reference).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "playback.h"
#include "session.h"

namespace headmotion::gui {

struct OrbitCamera {
    float yaw = 0.0f, pitch = 0.0f, zoom = 1.0f;  // radians, radians, > 1 closer
    void reset() { *this = OrbitCamera{}; }
};

struct AppState {
    Session session;
    std::unique_ptr<PlaybackClock> clock = openPlaybackClock(0, 0);
    OrbitCamera camera;
    float gain = 1.0f;
    std::vector<std::string> errors;  // shown in the window, newest last
    std::string folderBox;            // the "open experiment" path box
    std::string audioOption;          // --audio, used when config.json names no audio

    // Replaces the session (the old one stays on error, which goes to `errors`).
    void openExperiment(const std::string& dir);
    void resetClock();
    void report(const std::string& message);
};

}  // namespace headmotion::gui
