// Times the four feature sets (and the VAD) on one 4 kHz file; used by bench/features_bench.sh.
//
//   features_bench all  <audio>            time each set in-process, print a table
//   features_bench mfcc <audio> <out.f32>  load, mfccStatic with SPTK's exact energy, write raw
//                                          float32 frames x 13 (what `sptk mfcc -E` writes) —
//                                          the whole process is timed by the script against
//                                          the SPTK pipeline.
//   features_bench compare <a.f32> <b.f32> print how far two raw float32 files differ
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "headmotion/audio.h"
#include "headmotion/features.h"
#include "headmotion/vad.h"

using namespace headmotion;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class F>
double timeIt(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return secondsSince(t0);
}

std::vector<float> readRaw(const char* path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    std::vector<float> v(in ? std::size_t(in.tellg()) / sizeof(float) : 0);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3 || (std::strcmp(argv[1], "mfcc") == 0 && argc < 4)) {
        std::fprintf(stderr, "usage: features_bench all <audio> | features_bench mfcc <audio> <out.f32>\n");
        return 1;
    }
    const std::string mode = argv[1];
    if (mode == "compare") {
        if (argc < 4) return 1;
        const std::vector<float> a = readRaw(argv[2]), b = readRaw(argv[3]);
        if (a.size() != b.size()) {
            std::printf("  MISMATCH: %zu vs %zu values\n", a.size(), b.size());
            return 3;
        }
        double maxAbs = 0, maxRel = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const double d = std::abs(double(a[i]) - double(b[i]));
            maxAbs = std::max(maxAbs, d);
            maxRel = std::max(maxRel, d / std::max(1.0, std::abs(double(b[i]))));
        }
        std::printf("  %zu values: max |diff| %.3g, max |diff| / max(1, |sptk|) %.3g\n", a.size(), maxAbs, maxRel);
        return maxRel <= 1e-3 ? 0 : 3;
    }
    try {
        Signal s;
        // loadSpeech's result for a file that is already mono 4 kHz, without its extra copies.
        const double load = timeIt([&] {
            s = readAudio(argv[2]);
            if (s.channels != 1 || s.rate != kAnalysisRate) s = resample(mixToMono(s), kAnalysisRate);
        });
        if (mode == "mfcc") {
            MfccConfig exact;
            exact.energyFloor = 0.0;
            const Eigen::MatrixXf m = mfccStatic(s, exact);
            std::ofstream out(argv[3], std::ios::binary | std::ios::trunc);
            out.write(reinterpret_cast<const char*>(m.data()), std::streamsize(m.size() * sizeof(float)));
            return out ? 0 : 2;
        }
        std::printf("audio: %.1f s at %d Hz, %d frames (load %.2f s)\n", s.duration(), s.rate,
                    frameCount(s.samples.size()), load);
        double total = 0;
        auto report = [&](const char* name, double sec, Eigen::Index dims) {
            total += sec;
            std::printf("  %-9s %3lld dims  %7.3f s  (%.0fx real time)\n", name, (long long)dims, sec,
                        s.duration() / sec);
        };
        Eigen::MatrixXf f;
        double t = timeIt([&] { f = waveformFrames(s); });
        report("waveform", t, f.rows());
        t = timeIt([&] { f = mfcc39(s); });
        report("mfcc", t, f.rows());
        t = timeIt([&] { f = fbank27(s); });
        report("fbank", t, f.rows());
        t = timeIt([&] { f = f0e6(s); });
        report("f0e", t, f.rows());
        std::printf("  all four sets: %.3f s\n", total);
        std::vector<uint8_t> mask;
        t = timeIt([&] { mask = voiceActivity(s); });
        std::printf("  vad                 %7.3f s\n", t);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "features_bench: %s\n", e.what());
        return 2;
    }
}
