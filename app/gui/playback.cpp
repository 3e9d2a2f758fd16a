#include "playback.h"

#include <algorithm>
#include <cmath>

namespace headmotion::gui {

void LoopRange::set(double a, double b) {
    a = std::clamp(a, spanStart, spanEnd);
    b = std::clamp(b, spanStart, spanEnd);
    if (b - a < 0.05) a = spanStart, b = spanEnd;  // too short to loop: the whole span
    from = a;
    to = b;
}

double LoopRange::wrap(double t) const {
    const double span = to - from;
    if (span <= 0) return from;
    return t < to ? t : from + std::fmod(t - from, span);
}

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
    position_ = std::clamp(seconds, loop_.spanStart, loop_.spanEnd);
    since_ = Clock::now();
}

double SilentClock::time() const {
    if (!playing_) return position_;
    return loop_.wrap(position_ + std::chrono::duration<double>(Clock::now() - since_).count());
}

void SilentClock::setLoop(double from, double to) {
    position_ = time();
    since_ = Clock::now();
    loop_.set(from, to);
    if (position_ < loop_.from || position_ >= loop_.to) position_ = loop_.from;
}

std::unique_ptr<PlaybackClock> openPlaybackClock(double start, double end, const Signal* audio, ClockNotice& notice) {
    if (audio && audio->rate > 0 && !audio->samples.empty()) {
        std::string device;
        if (auto clock = openAudioClock(*audio, start, end, device)) {
            notice = {"sound: " + device, false};
            return clock;
        }
        notice = {"no sound device (" + device + "): silent clock", true};
    } else {
        notice = {"no audio: silent clock", false};
    }
    return std::make_unique<SilentClock>(start, end);
}

}  // namespace headmotion::gui
