// Where the live mode's samples come from: a microphone (PortAudio input) or a file played in
// real time (--live-from), both delivering mono blocks into one CaptureRing (capture_ring.h)
// with the capture time of each block's first sample on the steady clock (quiet_stderr.h
// steadySeconds), so everything after the ring is the same path.
//
//   std::string why;
//   auto mic = openMicrophone("", why);             // null: `why` names the device problem
//   auto file = openFileCapture("a.wav", false, why);  // InputError for a bad file
//   while (const CaptureBlock* b = source->ring().front()) { ...; source->ring().pop(); }
//
// Capture time: the microphone's is PortAudio's inputBufferAdcTime (moved onto the steady clock
// by the stream's own time at the callback), or the callback's moment less one buffer when the
// device reports none. A file's sample i is "captured" at start + i / rate; its block is
// delivered when its last sample's time has come, as a device delivers a buffer. With `play`,
// the file is played on the default output and the output callback is the pacer: a block's
// capture time is its DAC time, when it is heard.
//
// Counted (shown in the window): overruns, samples lost because the ring was full (the consumer
// fell behind) or the device flagged an input overflow; underruns, the device's input (or, when
// playing, output) underflow flags, and file blocks the pacer delivered more than one block
// late (the producer fell behind real time).
#pragma once
#include <atomic>
#include <memory>
#include <string>

#include "capture_ring.h"
#include "headmotion/audio.h"

namespace headmotion::gui {

class CaptureSource {
public:
    virtual ~CaptureSource() = default;
    CaptureRing& ring() { return *ring_; }
    int rate() const { return rate_; }
    const std::string& device() const { return device_; }  // "pulse (ALSA)", "file a.wav (paced by the clock)"
    long long overruns() const { return ring_->overruns() + deviceOverruns_.load(std::memory_order_relaxed); }
    long long underruns() const { return underruns_.load(std::memory_order_relaxed); }
    // Every sample delivered (a file at its end; a microphone never).
    virtual bool finished() const { return false; }

protected:
    void setUp(int rate, std::string device);
    std::unique_ptr<CaptureRing> ring_;
    int rate_ = 0;
    std::string device_;
    std::atomic<long long> deviceOverruns_{0}, underruns_{0};
};

// Blocks the file source delivers: 16 ms, a common device buffer.
inline constexpr double kFileBlockSeconds = 0.016;
// The ring holds this much audio, far more than a frame of the window takes, delivered in
// pushes (device buffers) of kShortestPush seconds or longer.
inline constexpr double kRingSeconds = 2.0, kShortestPush = 0.001;

// The default input device, or the first whose name contains `device` (any case). Null with
// `error` one line naming the problem: "no default input device", "no input device named 'X'",
// or PortAudio's error text.
std::unique_ptr<CaptureSource> openMicrophone(const std::string& device, std::string& error);

// `path` (mixed to mono, at its own rate) delivered in real time. `play`: also heard on the
// default output, which then paces it; `note` says when no output opened (then the clock paces
// it silently). InputError for a file readAudio refuses.
std::unique_ptr<CaptureSource> openFileCapture(const std::string& path, bool play, std::string& note);

}  // namespace headmotion::gui
