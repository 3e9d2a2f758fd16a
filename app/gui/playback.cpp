#include "playback.h"

#include <algorithm>
#include <cmath>

namespace headmotion::gui {

void SilentClock::play() {
    if (playing_) return;
    since_ = Clock::now();
    playing_ = true;
}

void SilentClock::pause() {
    position_ = time();
    playing_ = false;
}

void SilentClock::seek(double seconds) {
    position_ = std::clamp(seconds, start_, end_);
    since_ = Clock::now();
}

double SilentClock::time() const {
    if (!playing_) return position_;
    const double t = position_ + std::chrono::duration<double>(Clock::now() - since_).count();
    const double span = end_ - start_;
    return span > 0 ? start_ + std::fmod(t - start_, span) : start_;
}

std::unique_ptr<PlaybackClock> openPlaybackClock(double start, double end) { return std::make_unique<SilentClock>(start, end); }

}  // namespace headmotion::gui
