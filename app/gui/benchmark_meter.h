// --benchmark SECONDS: frames per second and resident memory, printed once a minute and at the end
// ("benchmark 60 s: 41.2 frames/s, cpu 38.1 ms/frame, resident 212.4 MB"), so bench/gui_bench.sh
// can compare the memory after 1 and after 10 minutes of looped playback. The CPU time per frame
// (all threads: llvmpipe's too) says what the frame costs when other work shares the cores.
#pragma once
#include <chrono>

namespace headmotion::gui {

// Resident set size of this process in bytes (/proc/self/statm), 0 when unknown.
double residentBytes();
// User + system CPU seconds of this process, all threads.
double cpuSeconds();

class BenchmarkMeter {
public:
    explicit BenchmarkMeter(double seconds) : seconds_(seconds), start_(Clock::now()), since_(start_) {}
    // Counts a frame; prints a line at each whole minute and at the end. true when time is up.
    bool frame();

private:
    using Clock = std::chrono::steady_clock;
    void print(double at, double fps, double cpuPerFrame) const;
    double seconds_;
    Clock::time_point start_, since_;
    long frames_ = 0, framesSince_ = 0;
    double cpuStart_ = cpuSeconds(), cpuSince_ = cpuStart_;
    int minutesPrinted_ = 0;
};

}  // namespace headmotion::gui
