// The playback clock the heads follow. Only a silent (steady_clock) clock exists here: there
// is no sound device on these machines. An audio output (PortAudio) would implement the same
// interface and report the time of the sample being heard, so the heads follow the sound.
#pragma once
#include <chrono>
#include <memory>

namespace headmotion::gui {

class PlaybackClock {
public:
    virtual ~PlaybackClock() = default;
    virtual void play() = 0;
    virtual void pause() = 0;
    virtual bool playing() const = 0;
    virtual void seek(double seconds) = 0;
    virtual double time() const = 0;  // seconds on the take's time axis
};

// Wall-clock time from the last seek; loops back to `start` after `end`.
class SilentClock : public PlaybackClock {
public:
    SilentClock(double start, double end) : start_(start), end_(end), position_(start) {}
    void play() override;
    void pause() override;
    bool playing() const override { return playing_; }
    void seek(double seconds) override;
    double time() const override;

private:
    using Clock = std::chrono::steady_clock;
    double start_, end_, position_;
    bool playing_ = false;
    Clock::time_point since_;
};

// The best clock available: today always a SilentClock.
std::unique_ptr<PlaybackClock> openPlaybackClock(double start, double end);

}  // namespace headmotion::gui
