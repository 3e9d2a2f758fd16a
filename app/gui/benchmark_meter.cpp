#include "benchmark_meter.h"

#include <algorithm>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace headmotion::gui {

double residentBytes() {
    long pages = 0, resident = 0;
    FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
    std::fclose(f);
    return n == 2 ? double(resident) * double(sysconf(_SC_PAGESIZE)) : 0;
}

double cpuSeconds() {
    rusage u{};
    if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void BenchmarkMeter::print(double at, double fps, double cpuPerFrame) const {
    std::printf("benchmark %.0f s: %.1f frames/s, cpu %.1f ms/frame, resident %.1f MB\n", at, fps, cpuPerFrame * 1e3, residentBytes() / 1e6);
    std::fflush(stdout);
}

bool BenchmarkMeter::frame() {
    ++frames_;
    ++framesSince_;
    const Clock::time_point now = Clock::now();
    const double at = std::chrono::duration<double>(now - start_).count();
    if (at >= 60.0 * (minutesPrinted_ + 1) && at < seconds_) {
        ++minutesPrinted_;
        const double cpu = cpuSeconds();
        print(at, double(framesSince_) / std::chrono::duration<double>(now - since_).count(), (cpu - cpuSince_) / double(framesSince_));
        cpuSince_ = cpu;
        since_ = now;
        framesSince_ = 0;
    }
    if (at < seconds_) return false;
    const double cpu = cpuSeconds();
    print(at, double(framesSince_) / std::max(1e-9, std::chrono::duration<double>(now - since_).count()),
          (cpu - cpuSince_) / double(std::max(1L, framesSince_)));
    std::printf("benchmark total: %.1f frames/s over %.0f s, cpu %.1f ms/frame\n", double(frames_) / at, at,
                1e3 * (cpu - cpuStart_) / double(frames_));
    std::fflush(stdout);
    return true;
}

}  // namespace headmotion::gui
