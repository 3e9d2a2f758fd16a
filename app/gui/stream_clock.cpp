#include "stream_clock.h"

#include <algorithm>
#include <cmath>

namespace headmotion::gui {

StreamClock::StreamClock(double rate, double latency)
    : rate_(rate > 0 ? rate : 1.0),
      latency_(std::isfinite(latency) ? std::clamp(latency, 0.0, 1.0) : 0.0),
      maxHold_(latency_ + kHoldMargin) {}

std::uint64_t StreamClock::seek(long frame, double now) {
    ++seek_;
    seekFrame_ = frame;
    seekAt_ = now;
    started_ = false;
    kept_ = next_ = 0;
    return seek_;
}

void StreamClock::report(const BufferReport& r) {
    const double dac = r.dacTime, stream = r.streamTime;
    const bool numbers = std::isfinite(dac) && dac != 0 && std::isfinite(stream) && stream != 0;
    bool sane = numbers;
    if (sane) {
        const double delay = dac - stream;  // far from the stream time: another time base, or garbage
        sane = delay >= -kEarlySlack && delay <= latency_ + kLateSlack;
    }
    if (numbers && havePrevDac_ && r.handed > prevHanded_) {
        // Between two reports the DAC time moves on by about the frames handed in between (less
        // after a late callback, more when the device ran dry). Going backwards, or by less than a
        // tenth of that, it is stale.
        const double handed = double(r.handed - prevHanded_) / rate_;
        if (dac - prevDac_ < 0.1 * handed) sane = false;
    }
    if (numbers) {
        havePrevDac_ = true;
        prevDac_ = dac;
        prevHanded_ = r.handed;
    }
    saneInARow_ = sane ? std::min(saneInARow_ + 1, 2) : 0;  // trusted from two sane reports in a row

    // When device frame 0 would have been heard, on the caller's clock, from this buffer: the
    // earliest of the last half second's. A callback that runs late reports its buffer heard late
    // (through ALSA's jack plugin the DAC time is the callback's moment + the buffer, so under
    // load it jitters by the callback's delay), while the device plays on in step.
    const double origin = r.at + (dacTrusted() ? dac - stream : latency_) - double(r.handed) / rate_;
    originAt_[std::size_t(nextOrigin_)] = r.at;
    origin_[std::size_t(nextOrigin_)] = origin;
    nextOrigin_ = (nextOrigin_ + 1) % kKept;
    origins_ = std::min(origins_ + 1, kKept);
    lineOrigin_ = origin;
    for (int i = 0; i < origins_; ++i)
        if (originAt_[std::size_t(i)] >= r.at - kOriginWindow) lineOrigin_ = std::min(lineOrigin_, origin_[std::size_t(i)]);

    if (r.seek != seek_) return;  // played before the last seek
    if (!started_) {
        started_ = true;
        startHanded_ = r.seekHanded;
        startFrame_ = r.seekFrame;
        // The clock may have moved on already (the hold ran out): it goes on from there.
        floorHanded_ = double(startHanded_) + std::max(0.0, r.at - (seekAt_ + maxHold_)) * rate_;
    }
    keptHanded_[std::size_t(next_)] = r.handed;
    keptFrame_[std::size_t(next_)] = r.frame;
    next_ = (next_ + 1) % kKept;
    kept_ = std::min(kept_ + 1, kKept);
}

double StreamClock::frameAt(double now) const {
    // No buffer after the seek yet: hold, at most maxHold, then run on the caller's clock.
    if (!started_) return double(seekFrame_) + std::max(0.0, now - (seekAt_ + maxHold_)) * rate_;
    const double h = std::max((now - lineOrigin_) * rate_, floorHanded_);  // the device frame heard now
    if (h < double(startHanded_)) return double(startFrame_);  // what was handed before the seek is still playing
    for (int i = 0; i < kept_; ++i) {
        const std::size_t k = std::size_t((next_ - 1 - i + kKept) % kKept);
        if (double(keptHanded_[k]) <= h) return double(keptFrame_[k]) + (h - double(keptHanded_[k]));
    }
    return double(startFrame_) + (h - double(startHanded_));
}

}  // namespace headmotion::gui
