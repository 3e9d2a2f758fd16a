// H.264 MP4 out (yuv420p, libx264 through FFmpeg's libavcodec/libavformat, +faststart so it
// plays in a browser while loading) with the take's audio muxed in as AAC. Frames are queued
// and converted/encoded/muxed on a worker thread, so rendering the next frame overlaps with
// encoding this one. The file appears under its name only when finish() succeeds.
//
//   VideoWriter video("out.mp4", {.width = 1280, .height = 720, .fps = 25}, &speech.original);
//   for (...) video.addFrame(rgba);       // RGBA, top row first, width*height*4 bytes
//   video.finish();                       // flush, trailer, rename into place
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/audio.h"

namespace headmotion::render {

struct VideoSettings {
    int width = 1280, height = 720;  // even
    int fps = 25;
    int crf = 20;                    // x264 quality (lower is better)
    std::string preset = "superfast";
};

// Time the encoder thread spent, summed over the frames so far (for benchmarks).
struct VideoStats {
    long frames = 0;
    double convertSeconds = 0;  // RGBA -> yuv420p
    double encodeSeconds = 0;   // x264, the AAC audio alongside, muxing
};

class VideoWriter {
public:
    // `audio` may be null (no audio stream); it is copied. Throws std::runtime_error when
    // FFmpeg lacks libx264/aac or the file cannot be created.
    VideoWriter(const std::string& path, const VideoSettings& settings, const Signal* audio);
    ~VideoWriter();  // without finish(): stops and removes the partial file
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;

    void addFrame(const std::vector<uint8_t>& rgba);
    void finish();
    long framesWritten() const;
    VideoStats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// PNG files (RGBA, top row first), written atomically.
void writePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);
// Reads a PNG as RGBA; InputError naming the file when it cannot.
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height);

}  // namespace headmotion::render
