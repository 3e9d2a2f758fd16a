// H.264 MP4 out (yuv420p, libx264 through FFmpeg's libavcodec/libavformat, +faststart so it
// plays in a browser while loading) with the take's audio muxed in as AAC. Frames are queued
// and converted/encoded/muxed on a worker thread, so rendering the next frame overlaps with
// encoding this one. The file appears under its name only when finish() succeeds. A frame that
// differs from the one before only inside some rectangles (the head boxes of a grid) can say
// so: only those and the previous frame's are converted to yuv420p again.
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
    // x264's frame threads. Fixed, never "auto": x264's output depends on its thread count, and
    // auto counts the cores this process may use, so the same clip would differ between machines
    // (or under taskset) and a test spread over a cluster would not be one process's. 3 is what
    // auto chose on the 2-core machine the results were made on. One thread measured ~1 ms less
    // CPU a frame in ffmpeg alone, but in the render loop it was no faster overall and became
    // the slowest stage on a shared machine.
    int threads = 3;
};

// Pixels x..x+width, y..y+height, y from the top.
struct PixelRect {
    int x = 0, y = 0, width = 0, height = 0;
};

// Time the encoder thread spent, summed over the frames so far (for benchmarks).
struct VideoStats {
    long frames = 0;
    double convertSeconds = 0;  // RGBA -> yuv420p (only the changed rectangles)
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
    // The same for a frame equal to the previous one outside `changed` (the first frame is
    // always converted whole).
    void addFrame(const std::vector<uint8_t>& rgba, const std::vector<PixelRect>& changed);
    void finish();
    long framesWritten() const;
    VideoStats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// BT.601 limited-range yuv420p (what the MP4 is tagged with) of the RGBA pixels in [x0, x1) x
// [y0, y1) (even bounds; chroma from the mean of each 2x2 block). Planes have their strides.
void rgbaToYuv420(const uint8_t* rgba, int width, int x0, int y0, int x1, int y1, uint8_t* yPlane, int yStride, uint8_t* uPlane,
                  uint8_t* vPlane, int uvStride);

// PNG files (RGBA, top row first), written atomically.
void writePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);
// Reads a PNG as RGBA; InputError naming the file when it cannot.
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height);

}  // namespace headmotion::render
