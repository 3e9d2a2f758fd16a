#include "app_state.h"

#include <cstdio>
#include <exception>

namespace headmotion::gui {

void AppState::report(const std::string& message) {
    std::fprintf(stderr, "headmotion-gui: %s\n", message.c_str());
    errors.push_back(message);
    if (errors.size() > 20) errors.erase(errors.begin());
}

void AppState::resetClock() {
    clock = openPlaybackClock(session.start, session.end);
    clock->seek(session.start);
}

void AppState::openExperiment(const std::string& dir) {
    try {
        session = loadExperiment(dir, audioOption);
        folderBox = dir;
        resetClock();
    } catch (const std::exception& e) {
        report(e.what());
    }
}

}  // namespace headmotion::gui
