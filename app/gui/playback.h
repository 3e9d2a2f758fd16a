// The playback clock the heads follow: PortAudio playing the take's audio and reporting the
// time of the sample being heard, or, without a sound device, a silent (steady_clock) clock.
// Both loop: over the whole span, or over a selection set with setLoop.
#pragma once
#include <chrono>
#include <memory>
#include <string>

#include "headmotion/audio.h"

namespace headmotion::gui {

class PlaybackClock {
public:
    virtual ~PlaybackClock() = default;
    virtual void play() = 0;
    virtual void pause() = 0;
    virtual bool playing() const = 0;
    virtual void seek(double seconds) = 0;
    virtual double time() const = 0;  // seconds on the take's time axis
    // Loops over [from, to) (inside the span) instead of the whole span; from >= to: the span.
    virtual void setLoop(double from, double to) = 0;
    virtual bool audible() const { return false; }
    // Frames of the take handed to the sound device so far (0 for the silent clock).
    virtual long long framesPlayed() const { return 0; }
};

// The loop range both clocks share: [start, end) of the span, or a selection inside it.
struct LoopRange {
    double spanStart = 0, spanEnd = 0, from = 0, to = 0;
    LoopRange(double start, double end) : spanStart(start), spanEnd(end), from(start), to(end) {}
    void set(double a, double b);
    double wrap(double t) const;  // folds t past `to` back into [from, to)
};

// Wall-clock time from the last seek.
class SilentClock : public PlaybackClock {
public:
    SilentClock(double start, double end) : loop_(start, end), position_(start) {}
    void play() override;
    void pause() override;
    bool playing() const override { return playing_; }
    void seek(double seconds) override;
    double time() const override;
    void setLoop(double from, double to) override;

private:
    using Clock = std::chrono::steady_clock;
    LoopRange loop_;
    double position_;
    bool playing_ = false;
    Clock::time_point since_;
};

// PortAudio on the default output device playing `audio` (file rate and channels) from the
// span [start, end) of the take's time axis, with `device` naming the device; nullptr with
// `device` saying why when none opens. The back-ends' own probing messages are kept off stderr
// (error.h libraryDiagnosticsWanted).
std::unique_ptr<PlaybackClock> openAudioClock(const Signal& audio, double start, double end, std::string& device);

// What plays the take: one line for the window and the terminal.
struct ClockNotice {
    std::string text;     // "sound: default (ALSA)", "no sound device (PortAudio: ...): silent clock"
    bool silent = false;  // the silent clock, though the take has audio
};

// The best clock available: the audio clock when `audio` has samples and a device opens, else a
// SilentClock; `notice` says which (and why not audio).
std::unique_ptr<PlaybackClock> openPlaybackClock(double start, double end, const Signal* audio, ClockNotice& notice);

}  // namespace headmotion::gui
