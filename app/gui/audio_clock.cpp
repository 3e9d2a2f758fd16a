// The PortAudio clock: the take's audio on the default output device; time() is the time of the
// sample leaving the DAC now (the last callback's first frame and its DAC time, advanced by the
// stream clock), so the heads follow what is heard, not what was last handed to the device.
// After a seek (and at play) it holds at the new position until that sample is heard.
// (bench/av_sync.sh measures it against JACK: before the hold, the DAC time was clamped away and
// the heads ran a device latency, 42 ms there, ahead of the sound.)
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <portaudio.h>

#include "playback.h"

namespace headmotion::gui {

namespace {

class PortAudioClock : public PlaybackClock {
public:
    PortAudioClock(const Signal& audio, double start, double end) : audio_(audio), loop_(start, end) {
        channels_ = std::clamp(audio_.channels, 1, 2);
        frame_ = long(start * audio_.rate);
        loopFrom_ = long(start * audio_.rate);
        loopTo_ = long(end * audio_.rate);
    }
    ~PortAudioClock() override {
        if (stream_) {
            Pa_StopStream(stream_);
            Pa_CloseStream(stream_);
        }
        Pa_Terminate();
    }

    // paNoError, or the error (the caller then drops this object).
    PaError open() {
        PaError e = Pa_Initialize();
        if (e != paNoError) return e;
        e = Pa_OpenDefaultStream(&stream_, 0, channels_, paFloat32, audio_.rate, paFramesPerBufferUnspecified, &PortAudioClock::callback,
                                 this);
        if (e != paNoError) {
            stream_ = nullptr;
            return e;
        }
        e = Pa_StartStream(stream_);
        return e;
    }

    void play() override {
        if (playing_) return;
        seek(double(frame_.load()) / audio_.rate);  // time() counts from now until the first buffer is heard
        playing_ = true;
    }
    void pause() override {
        const double t = time();
        playing_ = false;
        seek(t);
    }
    bool playing() const override { return playing_; }
    void seek(double seconds) override {
        const long f = long(std::clamp(seconds, loop_.spanStart, loop_.spanEnd) * audio_.rate);
        frame_ = f;
        pendingSeek_ = f;  // the callback may be running: it picks this up on its next buffer
        std::lock_guard<std::mutex> lock(timing_);
        heardFrame_ = holdFrame_ = f;
        heardAt_ = stream_ ? Pa_GetStreamTime(stream_) : 0;
        holdUntil_ = kForever;  // until the callback says when frame f is heard
    }
    double time() const override {
        if (!playing_) return double(frame_.load()) / audio_.rate;
        long f, hold;
        double at, holdUntil;
        {
            std::lock_guard<std::mutex> lock(timing_);
            f = heardFrame_;
            at = heardAt_;
            hold = holdFrame_;
            holdUntil = holdUntil_;
        }
        const double now = Pa_GetStreamTime(stream_);
        const double t = now < holdUntil ? double(hold) / audio_.rate : double(f) / audio_.rate + (now - at);
        std::lock_guard<std::mutex> lock(loopMutex_);
        return loop_.wrap(t);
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

private:
    static int callback(const void*, void* output, unsigned long frames, const PaStreamCallbackTimeInfo* info, PaStreamCallbackFlags,
                        void* self) {
        static_cast<PortAudioClock*>(self)->fill(static_cast<float*>(output), long(frames), info->outputBufferDacTime);
        return paContinue;
    }
    void fill(float* out, long frames, double dacTime) {
        if (!playing_) {
            std::fill(out, out + frames * channels_, 0.0f);
            return;
        }
        long f = frame_.load();
        const long sought = pendingSeek_.exchange(-1);
        if (sought >= 0) {
            f = sought;
            seekHeardAt_ = dacTime;
            seekToReport_ = true;
        }
        if (f >= loopTo_ || f < loopFrom_) f = loopFrom_;
        if (timing_.try_lock()) {  // never block the audio thread
            heardFrame_ = f;
            heardAt_ = dacTime;
            if (seekToReport_) holdUntil_ = seekHeardAt_;
            seekToReport_ = false;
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
    }

    Signal audio_;  // a copy: the session may be replaced while the stream runs
    LoopRange loop_;
    int channels_ = 1;
    PaStream* stream_ = nullptr;
    std::atomic<bool> playing_{false};
    std::atomic<long> frame_{0}, pendingSeek_{-1};
    std::atomic<long> loopFrom_{0}, loopTo_{0};
    mutable std::mutex timing_, loopMutex_;
    static constexpr double kForever = 1e300;
    long heardFrame_ = 0;  // the first frame of the last buffer filled, heard at heardAt_ (stream time)
    double heardAt_ = 0;
    long holdFrame_ = 0;   // the last seek: time() stays there until holdUntil_
    double holdUntil_ = 0;
    double seekHeardAt_ = 0;     // audio thread only: the sought frame's DAC time, not yet published
    bool seekToReport_ = false;  // audio thread only
};

}  // namespace

std::unique_ptr<PlaybackClock> openAudioClock(const Signal& audio, double start, double end, std::string& why) {
    auto clock = std::make_unique<PortAudioClock>(audio, start, end);
    const PaError e = clock->open();
    if (e != paNoError) {
        why = std::string("PortAudio: ") + Pa_GetErrorText(e);
        return nullptr;
    }
    return clock;
}

}  // namespace headmotion::gui
