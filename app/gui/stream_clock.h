// The audio clock's arithmetic, without PortAudio: which frame of the take is heard at a given
// moment, from what the audio callback reports about each buffer it fills (audio_clock.cpp feeds
// it; tests/gui/test_stream_clock.cpp feeds it hostile devices).
//
// A buffer's first frame is heard at its DAC time (PortAudio's outputBufferDacTime, taken as an
// offset from Pa_GetStreamTime in the callback), or, when the device's DAC times cannot be
// trusted (0, not advancing with the frames handed, going backwards, or far from the stream
// time), at the callback's moment plus the stream's reported output latency. The device plays
// its frames in step, so the clock is the line through the earliest of the last half second's
// buffers (a late callback reports late), at the sample rate. After a seek it holds at the new
// frame until the device plays it, but never longer than maxHold() when no buffer of the seek
// arrives, so the clock moves whatever the device reports.
#pragma once
#include <array>
#include <cstdint>

namespace headmotion::gui {

// What the audio callback knows about one buffer it filled.
struct BufferReport {
    long frame = 0;            // the take's frame the buffer starts with
    long long handed = 0;      // frames handed to the device before this buffer (silence too)
    double at = 0;             // when the callback ran, on the clock frameAt's `now` is read from (s)
    double dacTime = 0;        // the device's time the buffer's first frame is heard (0: unknown)
    double streamTime = 0;     // the device's time when the callback ran (Pa_GetStreamTime)
    std::uint64_t seek = 0;    // the seek this buffer plays after (StreamClock::seek's number)
    long long seekHanded = 0;  // `handed` of the first buffer after that seek
    long seekFrame = 0;        // and that buffer's first frame
};

class StreamClock {
public:
    // rate: the take's samples per second (the stream's); latency: the stream's output latency (s).
    StreamClock(double rate, double latency);

    // A seek (or the start of playback) to `frame` at `now`: the clock holds there until the
    // device plays it. Returns the seek's number, which the callback copies into its reports.
    std::uint64_t seek(long frame, double now);
    // Reports of buffers before the last seek only count towards trusting the DAC times.
    void report(const BufferReport& r);
    // The take's frame heard at `now` (fractional, not folded into a loop: past the loop's end it
    // goes on, as LoopRange::wrap expects).
    double frameAt(double now) const;

    bool dacTrusted() const { return saneInARow_ >= 2; }
    double maxHold() const { return maxHold_; }

    // How far a DAC time may sit from the stream time and still be believed: a buffer's first
    // frame is heard after the callback by at most the output latency (+ slack), or a little
    // before it when the device ran dry.
    static constexpr double kEarlySlack = 0.05, kLateSlack = 0.25;
    // The longest hold without a buffer after the seek: the latency and one buffer's wait.
    static constexpr double kHoldMargin = 0.15;

private:
    double rate_, latency_, maxHold_;
    // The trust in the device's DAC times.
    bool havePrevDac_ = false;
    double prevDac_ = 0;
    long long prevHanded_ = 0;
    int saneInARow_ = 0;
    // The last seek.
    std::uint64_t seek_ = 0;
    long seekFrame_ = 0;
    double seekAt_ = 0;
    // The line "device frame h is heard at lineOrigin_ + h / rate", from the last reports (any seek).
    static constexpr int kKept = 64;
    static constexpr double kOriginWindow = 0.5;
    std::array<double, kKept> originAt_{}, origin_{};
    int origins_ = 0, nextOrigin_ = 0;
    double lineOrigin_ = 0;
    // Buffers after the seek: the first one's device frame and take frame, and a floor (device
    // frame) the clock had already shown when it came, so the clock never steps back.
    bool started_ = false;
    long long startHanded_ = 0;
    long startFrame_ = 0;
    double floorHanded_ = 0;
    // The last buffers' (device frame, take frame): maps a device frame to the take inside the
    // buffer that holds it (loop wraps and loop changes between buffers stay exact).
    std::array<long long, kKept> keptHanded_{};
    std::array<long, kKept> keptFrame_{};
    int kept_ = 0, next_ = 0;
};

}  // namespace headmotion::gui
