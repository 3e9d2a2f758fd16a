#include "video_writer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unistd.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
}
#include <stb_image.h>
#include <stb_image_write.h>

#include "headmotion/error.h"

namespace headmotion::render {
namespace {

std::string averr(int code) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
    av_strerror(code, buf, sizeof buf);
    return buf;
}

void check(int code, const std::string& what) {
    if (code < 0) throw std::runtime_error("FFmpeg: " + what + ": " + averr(code));
}

// A rectangle grown to even bounds (one chroma sample covers 2x2 pixels), clipped to the frame.
PixelRect evenRect(const PixelRect& r, int width, int height) {
    const int x0 = std::clamp(r.x & ~1, 0, width), y0 = std::clamp(r.y & ~1, 0, height);
    const int x1 = std::clamp((r.x + r.width + 1) & ~1, 0, width), y1 = std::clamp((r.y + r.height + 1) & ~1, 0, height);
    return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

}  // namespace

void rgbaToYuv420(const uint8_t* rgba, int width, int x0, int y0, int x1, int y1, uint8_t* yPlane, int yStride, uint8_t* uPlane,
                  uint8_t* vPlane, int uvStride) {
    // 8-bit fixed point BT.601 (219/224 levels): simple loops the compiler vectorises; swscale's
    // generic path took 4-5 ms a 720p frame here, this well under 1.
    const int n = x1 - x0;
    for (int y = y0; y < y1; y += 2) {
        const uint8_t* a = rgba + (std::size_t(y) * width + x0) * 4;
        const uint8_t* b = a + std::size_t(width) * 4;
        uint8_t* ya = yPlane + std::size_t(y) * yStride + x0;
        uint8_t* yb = ya + yStride;
        for (int i = 0; i < n; ++i) {
            ya[i] = uint8_t(((66 * a[4 * i] + 129 * a[4 * i + 1] + 25 * a[4 * i + 2] + 128) >> 8) + 16);
            yb[i] = uint8_t(((66 * b[4 * i] + 129 * b[4 * i + 1] + 25 * b[4 * i + 2] + 128) >> 8) + 16);
        }
        uint8_t* u = uPlane + std::size_t(y / 2) * uvStride + x0 / 2;
        uint8_t* v = vPlane + std::size_t(y / 2) * uvStride + x0 / 2;
        for (int i = 0; i < n / 2; ++i) {
            const int r = a[8 * i] + a[8 * i + 4] + b[8 * i] + b[8 * i + 4];
            const int g = a[8 * i + 1] + a[8 * i + 5] + b[8 * i + 1] + b[8 * i + 5];
            const int bl = a[8 * i + 2] + a[8 * i + 6] + b[8 * i + 2] + b[8 * i + 6];
            // The sums are 4x the mean: shift by 2 more, rounding.
            u[i] = uint8_t(((-38 * r - 74 * g + 112 * bl + 512) >> 10) + 128);
            v[i] = uint8_t(((112 * r - 94 * g - 18 * bl + 512) >> 10) + 128);
        }
    }
}

struct VideoWriter::Impl {
    std::string path, tempPath;
    VideoSettings settings;
    Signal audio;  // mono or stereo at a rate AAC takes
    AVFormatContext* format = nullptr;
    AVCodecContext* videoCodec = nullptr;
    AVCodecContext* audioCodec = nullptr;
    AVStream* videoStream = nullptr;
    AVStream* audioStream = nullptr;
    AVFrame* yuv = nullptr;
    AVFrame* audioFrame = nullptr;
    AVPacket* packet = nullptr;
    std::vector<PixelRect> previousChanged;  // converted last frame: converted again this one
    bool anyConverted = false;
    std::size_t audioPosition = 0;  // next sample frame to encode
    std::atomic<long> frames{0};
    std::atomic<double> convertSeconds{0.0}, encodeSeconds{0.0};
    bool headerWritten = false, finished = false;

    std::mutex mutex;
    std::condition_variable changed;
    struct Frame {
        std::vector<uint8_t> rgba;
        std::vector<PixelRect> changed;
        bool whole = true;
    };
    std::deque<Frame> queue;
    std::vector<std::vector<uint8_t>> spare;  // recycled frame buffers
    bool closing = false;
    std::exception_ptr failure;
    std::thread worker;

    void drain(AVCodecContext* codec, AVStream* stream) {
        while (true) {
            const int r = avcodec_receive_packet(codec, packet);
            if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
            check(r, "encoding");
            av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
            packet->stream_index = stream->index;
            check(av_interleaved_write_frame(format, packet), "writing " + tempPath);
        }
    }

    // Audio up to sample frame `until` (exclusive), in whole encoder frames; `flush` pads the tail.
    void encodeAudio(std::size_t until, bool flush) {
        if (!audioCodec) return;
        const int frameSize = audioCodec->frame_size > 0 ? audioCodec->frame_size : 1024;
        const std::size_t total = audio.frames();
        until = std::min(until, total);
        while (audioPosition < until && (flush || audioPosition + frameSize <= until)) {
            check(av_frame_make_writable(audioFrame), "audio frame");
            const int channels = audio.channels;
            for (int c = 0; c < channels; ++c) {
                float* out = reinterpret_cast<float*>(audioFrame->data[c]);
                for (int i = 0; i < frameSize; ++i) {
                    const std::size_t at = audioPosition + i;
                    out[i] = at < total ? audio.samples[at * channels + c] : 0.0f;
                }
            }
            const int n = int(std::min<std::size_t>(frameSize, total - audioPosition));
            audioFrame->nb_samples = flush ? n : frameSize;
            audioFrame->pts = int64_t(audioPosition);
            check(avcodec_send_frame(audioCodec, audioFrame), "encoding audio");
            drain(audioCodec, audioStream);
            audioPosition += n;
        }
    }

    void encodeVideo(const Frame& frame) {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        // Keeps the planes' content (copies them if x264 still held the buffer): what is not
        // converted again is the previous frame's, equal there.
        check(av_frame_make_writable(yuv), "video frame");
        const int w = settings.width, h = settings.height;
        auto convert = [&](const PixelRect& r) {
            const PixelRect e = evenRect(r, w, h);
            if (e.width > 0 && e.height > 0)
                rgbaToYuv420(frame.rgba.data(), w, e.x, e.y, e.x + e.width, e.y + e.height, yuv->data[0], yuv->linesize[0], yuv->data[1],
                             yuv->data[2], yuv->linesize[1]);
        };
        if (frame.whole || !anyConverted) {
            convert({0, 0, w, h});
        } else {
            for (const PixelRect& r : previousChanged) convert(r);  // what they showed last frame is gone
            for (const PixelRect& r : frame.changed) convert(r);
        }
        anyConverted = true;
        previousChanged = frame.changed;
        const auto t1 = Clock::now();
        yuv->pts = frames;
        check(avcodec_send_frame(videoCodec, yuv), "encoding video");
        drain(videoCodec, videoStream);
        ++frames;
        // Keep the audio just ahead of the video so the muxer's interleaving queue stays short.
        if (audioCodec) encodeAudio(std::size_t(double(frames) / settings.fps * audio.rate) + audioCodec->frame_size, false);
        const auto t2 = Clock::now();
        convertSeconds = convertSeconds + std::chrono::duration<double>(t1 - t0).count();
        encodeSeconds = encodeSeconds + std::chrono::duration<double>(t2 - t1).count();
    }

    void run() {
        try {
            while (true) {
                Frame frame;
                {
                    std::unique_lock lock(mutex);
                    changed.wait(lock, [&] { return closing || !queue.empty(); });
                    if (queue.empty()) return;
                    frame = std::move(queue.front());
                    queue.pop_front();
                }
                changed.notify_all();
                encodeVideo(frame);
                std::lock_guard lock(mutex);
                spare.push_back(std::move(frame.rgba));
            }
        } catch (...) {
            std::lock_guard lock(mutex);
            failure = std::current_exception();
            queue.clear();
            changed.notify_all();
        }
    }

    void push(const std::vector<uint8_t>& rgba, const std::vector<PixelRect>& changed, bool whole);

    void rethrow() {
        std::lock_guard lock(mutex);
        if (failure) std::rethrow_exception(failure);
    }

    void release() {
        av_frame_free(&yuv);
        av_frame_free(&audioFrame);
        av_packet_free(&packet);
        avcodec_free_context(&videoCodec);
        avcodec_free_context(&audioCodec);
        if (format) {
            if (format->pb) avio_closep(&format->pb);
            avformat_free_context(format);
            format = nullptr;
        }
    }
};

VideoWriter::VideoWriter(const std::string& path, const VideoSettings& settings, const Signal* audio) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.path = path;
    m.tempPath = path + ".tmp-" + std::to_string(::getpid()) + ".mp4";
    m.settings = settings;
    if (settings.width <= 0 || settings.height <= 0 || settings.width % 2 || settings.height % 2)
        throw std::runtime_error("video size must be even, got " + std::to_string(settings.width) + "x" + std::to_string(settings.height));
    // FFmpeg's info lines (x264's settings, the muxer's second pass) are noise between the
    // progress lines; its errors still print.
    if (!libraryDiagnosticsWanted()) av_log_set_level(AV_LOG_ERROR);
    try {
        check(avformat_alloc_output_context2(&m.format, nullptr, "mp4", m.tempPath.c_str()), "mp4 muxer");
        const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
        if (!h264) throw std::runtime_error("FFmpeg has no libx264 encoder (install Debian's libavcodec59 with x264)");
        m.videoStream = avformat_new_stream(m.format, nullptr);
        m.videoCodec = avcodec_alloc_context3(h264);
        AVCodecContext* v = m.videoCodec;
        v->width = settings.width;
        v->height = settings.height;
        v->time_base = AVRational{1, settings.fps};
        v->framerate = AVRational{settings.fps, 1};
        v->pix_fmt = AV_PIX_FMT_YUV420P;
        v->gop_size = settings.fps * 2;
        v->colorspace = AVCOL_SPC_SMPTE170M;  // BT.601, as rgbaToYuv420 converts
        v->color_range = AVCOL_RANGE_MPEG;
        av_opt_set(v->priv_data, "preset", settings.preset.c_str(), 0);
        av_opt_set(v->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
        av_opt_set(v->priv_data, "profile", "high", 0);
        v->thread_count = settings.threads;
        if (m.format->oformat->flags & AVFMT_GLOBALHEADER) v->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
        check(avcodec_open2(v, h264, nullptr), "opening libx264");
        check(avcodec_parameters_from_context(m.videoStream->codecpar, v), "video parameters");
        m.videoStream->time_base = v->time_base;
        m.videoStream->avg_frame_rate = v->framerate;

        if (audio && audio->frames() > 0) {
            const AVCodec* aac = avcodec_find_encoder(AV_CODEC_ID_AAC);
            if (!aac) throw std::runtime_error("FFmpeg has no AAC encoder");
            Signal a = audio->channels > 2 ? mixToMono(*audio) : *audio;
            const int aacRates[] = {96000, 88200, 64000, 48000, 44100, 32000, 24000, 22050, 16000, 12000, 11025, 8000};
            if (std::find(std::begin(aacRates), std::end(aacRates), a.rate) == std::end(aacRates)) a = resample(a, 48000);
            m.audio = std::move(a);
            m.audioStream = avformat_new_stream(m.format, nullptr);
            m.audioCodec = avcodec_alloc_context3(aac);
            AVCodecContext* c = m.audioCodec;
            c->sample_fmt = AV_SAMPLE_FMT_FLTP;
            c->sample_rate = m.audio.rate;
            av_channel_layout_default(&c->ch_layout, m.audio.channels);
            c->bit_rate = 64000 * m.audio.channels;
            c->time_base = AVRational{1, m.audio.rate};
            if (m.format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
            check(avcodec_open2(c, aac, nullptr), "opening the AAC encoder");
            check(avcodec_parameters_from_context(m.audioStream->codecpar, c), "audio parameters");
            m.audioStream->time_base = c->time_base;
            m.audioFrame = av_frame_alloc();
            m.audioFrame->format = c->sample_fmt;
            m.audioFrame->sample_rate = c->sample_rate;
            av_channel_layout_copy(&m.audioFrame->ch_layout, &c->ch_layout);
            m.audioFrame->nb_samples = c->frame_size > 0 ? c->frame_size : 1024;
            check(av_frame_get_buffer(m.audioFrame, 0), "audio frame");
        }

        m.yuv = av_frame_alloc();
        m.yuv->format = AV_PIX_FMT_YUV420P;
        m.yuv->width = settings.width;
        m.yuv->height = settings.height;
        check(av_frame_get_buffer(m.yuv, 0), "video frame");
        m.packet = av_packet_alloc();
        check(avio_open(&m.format->pb, m.tempPath.c_str(), AVIO_FLAG_WRITE), "creating " + m.tempPath);
        AVDictionary* options = nullptr;
        av_dict_set(&options, "movflags", "+faststart", 0);
        const int r = avformat_write_header(m.format, &options);
        av_dict_free(&options);
        check(r, "writing the header of " + m.tempPath);
        m.headerWritten = true;
    } catch (...) {
        m.release();
        std::error_code ec;
        std::filesystem::remove(m.tempPath, ec);
        throw;
    }
    m.worker = std::thread([&m] { m.run(); });
}

VideoWriter::~VideoWriter() {
    Impl& m = *impl_;
    {
        std::lock_guard lock(m.mutex);
        m.closing = true;
        if (!m.finished) m.queue.clear();
    }
    m.changed.notify_all();
    if (m.worker.joinable()) m.worker.join();
    if (!m.finished) {
        m.release();
        std::error_code ec;
        std::filesystem::remove(m.tempPath, ec);
    }
}

void VideoWriter::addFrame(const std::vector<uint8_t>& rgba) { impl_->push(rgba, {}, true); }

void VideoWriter::addFrame(const std::vector<uint8_t>& rgba, const std::vector<PixelRect>& changed) { impl_->push(rgba, changed, false); }

void VideoWriter::Impl::push(const std::vector<uint8_t>& rgba, const std::vector<PixelRect>& changed, bool whole) {
    Impl& m = *this;
    if (rgba.size() != std::size_t(m.settings.width) * m.settings.height * 4)
        throw std::runtime_error("VideoWriter: frame of " + std::to_string(rgba.size()) + " bytes, expected " +
                                 std::to_string(std::size_t(m.settings.width) * m.settings.height * 4));
    std::vector<uint8_t> copy;
    {
        std::unique_lock lock(m.mutex);
        m.changed.wait(lock, [&] { return m.queue.size() < 3 || m.failure; });
        if (m.failure) std::rethrow_exception(m.failure);
        if (!m.spare.empty()) {
            copy = std::move(m.spare.back());
            m.spare.pop_back();
        }
    }
    copy.assign(rgba.begin(), rgba.end());
    {
        std::lock_guard lock(m.mutex);
        m.queue.push_back({std::move(copy), changed, whole});
    }
    m.changed.notify_all();
}

long VideoWriter::framesWritten() const { return impl_->frames; }

VideoStats VideoWriter::stats() const { return {impl_->frames, impl_->convertSeconds, impl_->encodeSeconds}; }

void VideoWriter::finish() {
    Impl& m = *impl_;
    {
        std::lock_guard lock(m.mutex);
        m.closing = true;
    }
    m.changed.notify_all();
    if (m.worker.joinable()) m.worker.join();
    m.rethrow();
    if (m.audioCodec) {
        m.encodeAudio(m.audio.frames(), true);
        check(avcodec_send_frame(m.audioCodec, nullptr), "flushing audio");
        m.drain(m.audioCodec, m.audioStream);
    }
    check(avcodec_send_frame(m.videoCodec, nullptr), "flushing video");
    m.drain(m.videoCodec, m.videoStream);
    check(av_write_trailer(m.format), "finishing " + m.tempPath);
    m.release();
    std::error_code ec;
    std::filesystem::rename(m.tempPath, m.path, ec);
    if (ec) throw InputError(m.path + ": cannot rename the finished video into place: " + ec.message());
    m.finished = true;
}

void writePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
    const std::string temp = path + ".tmp-" + std::to_string(::getpid()) + ".png";
    if (!stbi_write_png(temp.c_str(), width, height, 4, rgba.data(), width * 4)) {
        std::remove(temp.c_str());
        throw InputError(path + ": cannot write the PNG");
    }
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) throw InputError(path + ": cannot rename the PNG into place: " + ec.message());
}

std::vector<uint8_t> readPng(const std::string& path, int& width, int& height) {
    int comps = 0;
    unsigned char* data = stbi_load(path.c_str(), &width, &height, &comps, 4);
    if (!data) failInput(path, "", std::string("cannot read the image: ") + (stbi_failure_reason() ? stbi_failure_reason() : "unknown"));
    std::vector<uint8_t> out(data, data + std::size_t(width) * height * 4);
    stbi_image_free(data);
    return out;
}

}  // namespace headmotion::render
