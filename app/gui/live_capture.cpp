#include "live_capture.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <thread>

#include <portaudio.h>

#include "quiet_stderr.h"

namespace headmotion::gui {

void CaptureSource::setUp(int rate, std::string device) {
    rate_ = rate;
    device_ = std::move(device);
    // A push takes whole blocks: room for kRingSeconds of pushes as short as kShortestPush, or of
    // full blocks.
    const double blockSeconds = double(CaptureBlock::kBlockSamples) / rate;
    ring_ = std::make_unique<CaptureRing>(std::size_t(std::ceil(kRingSeconds / std::min(blockSeconds, kShortestPush))) + 2, rate);
}

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string deviceLabel(PaDeviceIndex index) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(index);
    if (!d) return "?";
    const PaHostApiInfo* api = Pa_GetHostApiInfo(d->hostApi);
    return std::string(d->name ? d->name : "?") + (api && api->name ? std::string(" (") + api->name + ")" : "");
}

// Holds PortAudio initialised for one stream (PortAudio counts its initialisations).
class PortAudioStream {
public:
    ~PortAudioStream() { close(); }
    PaError init() {
        QuietStderr quiet;
        const PaError e = Pa_Initialize();
        initialised_ = e == paNoError;
        return e;
    }
    void close() {
        QuietStderr quiet;
        if (stream_) {
            Pa_StopStream(stream_);
            Pa_CloseStream(stream_);
            stream_ = nullptr;
        }
        if (initialised_) Pa_Terminate();
        initialised_ = false;
    }
    PaStream* stream_ = nullptr;

private:
    bool initialised_ = false;
};

// A DAC/ADC time from the stream's clock onto the steady clock, through the stream time now.
double onSteadyClock(PaStream* stream, double deviceTime) { return steadySeconds() - (Pa_GetStreamTime(stream) - deviceTime); }

class Microphone : public CaptureSource {
public:
    ~Microphone() override { pa_.close(); }

    bool open(const std::string& wanted, std::string& error) {
        if (const PaError e = pa_.init(); e != paNoError) {
            error = std::string("PortAudio: ") + Pa_GetErrorText(e);
            return false;
        }
        QuietStderr quiet;
        PaDeviceIndex index = paNoDevice;
        if (wanted.empty()) {
            index = Pa_GetDefaultInputDevice();
            if (index == paNoDevice) {
                error = "no default input device";
                return false;
            }
        } else {
            for (PaDeviceIndex i = 0; i < Pa_GetDeviceCount(); ++i) {
                const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
                if (d && d->maxInputChannels > 0 && d->name && lower(d->name).find(lower(wanted)) != std::string::npos) {
                    index = i;
                    break;
                }
            }
            if (index == paNoDevice) {
                error = "no input device named '" + wanted + "'";
                return false;
            }
        }
        const PaDeviceInfo* info = Pa_GetDeviceInfo(index);
        PaStreamParameters in{};
        in.device = index;
        in.channelCount = 1;
        in.sampleFormat = paFloat32;
        in.suggestedLatency = info ? info->defaultLowInputLatency : 0.02;
        const int rate = info && info->defaultSampleRate > 0 ? int(std::lround(info->defaultSampleRate)) : 48000;
        setUp(rate, deviceLabel(index));
        PaError e = Pa_OpenStream(&pa_.stream_, &in, nullptr, rate, paFramesPerBufferUnspecified, paNoFlag, &Microphone::callback, this);
        if (e == paNoError) e = Pa_StartStream(pa_.stream_);
        if (e != paNoError) {
            error = deviceLabel(index) + ": PortAudio: " + Pa_GetErrorText(e);
            return false;
        }
        return true;
    }

private:
    static int callback(const void* input, void*, unsigned long frames, const PaStreamCallbackTimeInfo* time, PaStreamCallbackFlags flags,
                        void* self) {
        auto* m = static_cast<Microphone*>(self);
        if (flags & paInputOverflow) m->deviceOverruns_.fetch_add(1, std::memory_order_relaxed);
        if (flags & paInputUnderflow) m->underruns_.fetch_add(1, std::memory_order_relaxed);
        const double captured = time && time->inputBufferAdcTime > 0 ? onSteadyClock(m->pa_.stream_, time->inputBufferAdcTime)
                                                                     : steadySeconds() - double(frames) / m->rate_;
        if (input) m->ring_->push(static_cast<const float*>(input), frames, captured);
        return paContinue;
    }

    PortAudioStream pa_;
};

class FileCapture : public CaptureSource {
public:
    explicit FileCapture(const std::string& path) : mono_(mixToMono(readAudio(path))) {
        block_ = std::max<long>(1, std::lround(kFileBlockSeconds * mono_.rate));
    }
    ~FileCapture() override {
        stop_ = true;
        if (pacer_.joinable()) pacer_.join();
        pa_.close();
    }
    bool finished() const override { return next_.load() >= long(mono_.samples.size()); }

    // The default output paces the file; false (and `note`) when none opens.
    bool play(const std::string& path, std::string& note) {
        if (const PaError e = pa_.init(); e != paNoError) {
            note = std::string("PortAudio: ") + Pa_GetErrorText(e);
            return false;
        }
        QuietStderr quiet;
        PaError e = Pa_OpenDefaultStream(&pa_.stream_, 0, 1, paFloat32, mono_.rate, (unsigned long)block_, &FileCapture::output, this);
        if (e == paNoError) {
            setUp(mono_.rate, "file " + std::filesystem::path(path).filename().string() + " (played on " + deviceLabel(Pa_GetDefaultOutputDevice()) + ")");
            e = Pa_StartStream(pa_.stream_);
        }
        if (e != paNoError) {
            note = std::string("no sound output (PortAudio: ") + Pa_GetErrorText(e) + "): the file is paced by the clock, silently";
            pa_.close();
            return false;
        }
        return true;
    }
    void paceSilently(const std::string& path) {
        setUp(mono_.rate, "file " + std::filesystem::path(path).filename().string() + " (paced by the clock)");
        pacer_ = std::thread([this] { pace(); });
    }

private:
    // Blocks as a device delivers them: each once its last sample's time has come.
    void pace() {
        const double start = steadySeconds();
        const double period = double(block_) / mono_.rate;
        for (long at = 0; at < long(mono_.samples.size()) && !stop_; at += block_) {
            const long n = std::min<long>(block_, long(mono_.samples.size()) - at);
            const double due = start + double(at + n) / mono_.rate;
            const double now = steadySeconds();
            if (now < due) std::this_thread::sleep_for(std::chrono::duration<double>(due - now));
            else if (now - due > period) underruns_.fetch_add(1, std::memory_order_relaxed);
            ring_->push(&mono_.samples[std::size_t(at)], std::size_t(n), start + double(at) / mono_.rate);
            next_.store(at + n);
        }
    }
    static int output(const void*, void* out, unsigned long frames, const PaStreamCallbackTimeInfo* time, PaStreamCallbackFlags flags, void* self) {
        auto* f = static_cast<FileCapture*>(self);
        if (flags & paOutputUnderflow) f->underruns_.fetch_add(1, std::memory_order_relaxed);
        float* o = static_cast<float*>(out);
        const long total = long(f->mono_.samples.size()), at = f->next_.load();
        const long n = std::clamp<long>(total - at, 0, long(frames));
        std::copy_n(f->mono_.samples.data() + at, n, o);
        std::fill(o + n, o + frames, 0.0f);
        if (n > 0) {
            const double heard = time && time->outputBufferDacTime > 0 ? onSteadyClock(f->pa_.stream_, time->outputBufferDacTime) : steadySeconds();
            f->ring_->push(o, std::size_t(n), heard);
            f->next_.store(at + n);
        }
        return at + n >= total ? paComplete : paContinue;
    }

    Signal mono_;
    long block_ = 1;
    std::atomic<long> next_{0};
    std::atomic<bool> stop_{false};
    std::thread pacer_;
    PortAudioStream pa_;
};

}  // namespace

std::unique_ptr<CaptureSource> openMicrophone(const std::string& device, std::string& error) {
    auto m = std::make_unique<Microphone>();
    if (!m->open(device, error)) return nullptr;
    return m;
}

std::unique_ptr<CaptureSource> openFileCapture(const std::string& path, bool play, std::string& note) {
    auto f = std::make_unique<FileCapture>(path);
    if (!play || !f->play(path, note)) f->paceSilently(path);
    return f;
}

}  // namespace headmotion::gui
