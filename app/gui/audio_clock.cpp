// The PortAudio clock: the take's audio on the default output device; time() is the sample
// leaving the device now, as StreamClock (stream_clock.h) works it out from the callback's
// reports: the DAC time when the device's are believable, else the callback's moment plus the
// stream's output latency. After a seek (and at play) it holds at the new position until that
// sample is heard, for a bounded time.
// (bench/av_sync.sh measures it against JACK: before the hold, the DAC time was clamped away and
// the heads ran a device latency, 42 ms there, ahead of the sound.)
//
// Threads: everything the callback and the window share is under timing_, which the callback
// only try_locks (the audio thread never waits). A seek is published with its number under that
// lock, and each report carries the number of the seek it plays after, so a report cannot be
// lost against a seek. (It could before: seek() published the new position, then set "hold
// until heard" under the lock; a callback that ran in between had already reported the sample's
// DAC time, and the clock held forever. ALSA's null device calls back ~500,000 times a second,
// so under load it happened: Gui.AudioClockFallsBack... saw the playhead never move.)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <portaudio.h>

#include "headmotion/error.h"

#include "playback.h"
#include "quiet_stderr.h"
#include "stream_clock.h"

namespace headmotion::gui {

namespace {

class PortAudioClock : public PlaybackClock {
public:
    PortAudioClock(const Signal& audio, double start, double end)
        : audio_(audio), loop_(start, end), clock_(audio_.rate, 0.0) {
        channels_ = std::clamp(audio_.channels, 1, 2);
        paused_ = start;
        frame_ = long(start * audio_.rate);
        loopFrom_ = long(start * audio_.rate);
        loopTo_ = long(end * audio_.rate);
    }
    ~PortAudioClock() override {
        QuietStderr quiet;
        if (stream_) {
            Pa_StopStream(stream_);
            Pa_CloseStream(stream_);
        }
        Pa_Terminate();
    }

    // paNoError with `device` naming the output ("default (ALSA)"), or the error (the caller
    // then drops this object).
    PaError open(std::string& device) {
        QuietStderr quiet;
        PaError e = Pa_Initialize();
        if (e != paNoError) return e;
        e = Pa_OpenDefaultStream(&stream_, 0, channels_, paFloat32, audio_.rate, paFramesPerBufferUnspecified, &PortAudioClock::callback,
                                 this);
        if (e != paNoError) {
            stream_ = nullptr;
            return e;
        }
        const PaStreamInfo* info = Pa_GetStreamInfo(stream_);
        clock_ = StreamClock(audio_.rate, info ? info->outputLatency : 0.0);  // before the callback runs
        device = deviceName();
        return Pa_StartStream(stream_);
    }

    void play() override {
        if (playing_) return;
        std::lock_guard<std::mutex> lock(timing_);
        startSeek(long(paused_ * audio_.rate));  // time() holds from now until the first buffer is heard
        playing_ = true;
    }
    void pause() override {
        if (!playing_) return;
        paused_ = time();
        playing_ = false;
    }
    bool playing() const override { return playing_; }
    void seek(double seconds) override {
        seconds = std::clamp(seconds, loop_.spanStart, loop_.spanEnd);
        if (!playing_) {
            paused_ = seconds;
            return;
        }
        std::lock_guard<std::mutex> lock(timing_);
        startSeek(long(seconds * audio_.rate));
    }
    double time() const override {
        if (!playing_) return paused_;
        double f;
        {
            std::lock_guard<std::mutex> lock(timing_);
            f = clock_.frameAt(steadySeconds());
        }
        std::lock_guard<std::mutex> lock(loopMutex_);
        return loop_.wrap(f / audio_.rate);
    }
    void setLoop(double from, double to) override {
        const double t = time();
        {
            std::lock_guard<std::mutex> lock(loopMutex_);
            loop_.set(from, to);
            loopFrom_ = long(loop_.from * audio_.rate);
            loopTo_ = long(loop_.to * audio_.rate);
        }
        if (t < loop_.from || t >= loop_.to) seek(loop_.from);
    }
    bool audible() const override { return true; }
    long long framesPlayed() const override { return played_; }

private:
    static std::string deviceName() {
        const PaDeviceIndex index = Pa_GetDefaultOutputDevice();
        const PaDeviceInfo* d = index == paNoDevice ? nullptr : Pa_GetDeviceInfo(index);
        if (!d) return "the default output";
        const PaHostApiInfo* api = Pa_GetHostApiInfo(d->hostApi);
        return std::string(d->name ? d->name : "?") + (api && api->name ? std::string(" (") + api->name + ")" : "");
    }

    // Under timing_.
    void startSeek(long frame) {
        pendingSeek_ = clock_.seek(frame, steadySeconds());
        pendingFrame_ = frame;
        seekPending_ = true;
    }

    static int callback(const void*, void* output, unsigned long frames, const PaStreamCallbackTimeInfo* info, PaStreamCallbackFlags,
                        void* self) {
        static_cast<PortAudioClock*>(self)->fill(static_cast<float*>(output), long(frames), info->outputBufferDacTime);
        return paContinue;
    }
    void fill(float* out, long frames, double dacTime) {
        const bool locked = playing_ && timing_.try_lock();
        if (!locked && (!playing_ || seekPending_)) {  // paused, or a seek not picked up yet: silence
            std::fill(out, out + frames * channels_, 0.0f);
            handed_ += frames;
            return;
        }
        long f = frame_;
        const bool sought = locked && seekPending_;
        if (sought) {
            f = pendingFrame_;
            seek_ = pendingSeek_;
            seekPending_ = false;
        }
        if (f >= loopTo_ || f < loopFrom_) f = loopFrom_;
        if (sought) {
            seekHanded_ = handed_;
            seekFrame_ = f;
        }
        if (locked) {
            BufferReport r;
            r.frame = f;
            r.handed = handed_;
            r.at = steadySeconds();
            r.dacTime = dacTime;
            r.streamTime = Pa_GetStreamTime(stream_);  // the time base the DAC time is documented in
            r.seek = seek_;
            r.seekHanded = seekHanded_;
            r.seekFrame = seekFrame_;
            clock_.report(r);
            timing_.unlock();
        }
        const long total = long(audio_.frames());
        for (long i = 0; i < frames; ++i, ++f) {
            if (f >= loopTo_) f = loopFrom_;
            for (int c = 0; c < channels_; ++c) {
                const int src = std::min(c, audio_.channels - 1);
                out[i * channels_ + c] = f >= 0 && f < total ? audio_.samples[std::size_t(f) * audio_.channels + src] : 0.0f;
            }
        }
        frame_ = f;
        handed_ += frames;
        played_ += frames;
    }

    Signal audio_;  // a copy: the session may be replaced while the stream runs
    LoopRange loop_;
    int channels_ = 1;
    PaStream* stream_ = nullptr;
    std::atomic<bool> playing_{false};
    double paused_ = 0;  // window thread: the position while paused
    std::atomic<long> loopFrom_{0}, loopTo_{0};
    std::atomic<long long> played_{0};
    mutable std::mutex timing_, loopMutex_;
    // Under timing_.
    StreamClock clock_;
    std::uint64_t pendingSeek_ = 0;
    long pendingFrame_ = 0;
    std::atomic<bool> seekPending_{false};  // also read without the lock, to keep silent until the seek is taken
    // Audio thread only.
    long frame_ = 0;             // the next frame to hand over
    long long handed_ = 0;       // frames handed to the device so far
    std::uint64_t seek_ = 0;     // the seek being played, its first buffer's device frame and take frame
    long long seekHanded_ = 0;
    long seekFrame_ = 0;
};

}  // namespace

std::unique_ptr<PlaybackClock> openAudioClock(const Signal& audio, double start, double end, std::string& device) {
    auto clock = std::make_unique<PortAudioClock>(audio, start, end);
    const PaError e = clock->open(device);
    if (e != paNoError) {
        device = std::string("PortAudio: ") + Pa_GetErrorText(e);
        return nullptr;
    }
    return clock;
}

}  // namespace headmotion::gui
