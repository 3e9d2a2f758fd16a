// Framing, deltas and the small shared helpers of the feature module.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "headmotion/features.h"
#include "internal.h"

namespace headmotion {

namespace detail {

void requireAnalysisSignal(const Signal& signal, const char* who) {
    if (signal.channels != 1 || signal.rate != kAnalysisRate)
        throw std::invalid_argument(std::string(who) + ": needs a mono " +
                                    std::to_string(kAnalysisRate) + " Hz signal, got " +
                                    std::to_string(signal.channels) + " channel(s) at " +
                                    std::to_string(signal.rate) + " Hz");
}

std::vector<float> frameLogEnergy(const Signal& mono4k, double scale, double energyFloor) {
    const int frames = frameCount(mono4k.samples.size());
    const long n = long(mono4k.samples.size());
    const float* s = mono4k.samples.data();
    std::vector<float> energy(static_cast<std::size_t>(frames), 0.0f);
#pragma omp parallel for schedule(static)
    for (int t = 0; t < frames; ++t) {
        const long begin = std::max<long>(0, long(t) * kFrameShift - kFrameLength / 2);
        const long end = std::min<long>(n, long(t) * kFrameShift + kFrameLength / 2);
        double sum = 0.0;
        for (long i = begin; i < end; ++i) {
            const double v = double(s[i]) * scale;
            sum += v * v;
        }
        if (energyFloor > 0.0)
            energy[std::size_t(t)] = float(std::log(std::max(sum, energyFloor)));
        else
            energy[std::size_t(t)] = sum <= 0.0 ? -1.0e10f : float(std::log(sum));
    }
    return energy;
}

std::vector<double> movingAverage(const std::vector<double>& x, int length) {
    const long n = long(x.size());
    if (length <= 1 || n == 0) return x;
    const long before = length / 2, after = (length - 1) / 2;
    // Prefix sums: O(n) whatever the length.
    std::vector<double> prefix(static_cast<std::size_t>(n) + 1, 0.0);
    for (long i = 0; i < n; ++i) prefix[std::size_t(i) + 1] = prefix[std::size_t(i)] + x[std::size_t(i)];
    std::vector<double> y(x.size());
    for (long t = 0; t < n; ++t) {
        const long a = std::max<long>(0, t - before), b = std::min<long>(n - 1, t + after);
        y[std::size_t(t)] = (prefix[std::size_t(b) + 1] - prefix[std::size_t(a)]) / double(b - a + 1);
    }
    return y;
}

}  // namespace detail

int frameCount(std::size_t samples) {
    return int((samples + kFrameShift - 1) / kFrameShift);
}

Eigen::MatrixXf waveformFrames(const Signal& mono4k) {
    detail::requireAnalysisSignal(mono4k, "waveformFrames");
    const int frames = frameCount(mono4k.samples.size());
    const long n = long(mono4k.samples.size());
    const float* s = mono4k.samples.data();
    Eigen::MatrixXf out(kFrameLength, frames);
#pragma omp parallel for schedule(static)
    for (int t = 0; t < frames; ++t) {
        const long start = long(t) * kFrameShift - kFrameLength / 2;
        float* col = out.col(t).data();
        for (int i = 0; i < kFrameLength; ++i) {
            const long j = start + i;
            col[i] = (j >= 0 && j < n) ? s[j] : 0.0f;
        }
    }
    return out;
}

Eigen::MatrixXf muLaw(const Eigen::MatrixXf& samples, double mu) {
    if (!(mu >= 0.0) || !std::isfinite(mu)) throw std::invalid_argument("muLaw: mu must be finite and >= 0");
    if (mu == 0.0) return samples;
    const double norm = 1.0 / std::log1p(mu);
    return samples.unaryExpr([mu, norm](float x) {
        if (std::isnan(x)) return x;  // a NaN must still stop training, not become a full-scale sample
        const double a = std::min(1.0, std::fabs(double(x)));
        return float(std::copysign(std::log1p(mu * a) * norm, double(x)));
    });
}

namespace detail {

void deltasInto(const Eigen::Ref<const Eigen::MatrixXf>& statics, const std::vector<std::vector<double>>& windows,
                Eigen::Ref<Eigen::MatrixXf> out) {
    for (const auto& w : windows)
        if (w.empty() || w.size() % 2 == 0)
            throw std::invalid_argument("deltas: each window needs an odd number of coefficients");
    const Eigen::Index dims = statics.rows(), frames = statics.cols();
    if (out.rows() != dims * Eigen::Index(windows.size()) || out.cols() != frames)
        throw std::invalid_argument("deltas: output has the wrong size");
    for (std::size_t k = 0; k < windows.size(); ++k) {
        const auto& w = windows[k];
        const long half = long(w.size() / 2);
        const Eigen::Index base = dims * Eigen::Index(k);
#pragma omp parallel for schedule(static) if (frames > 4096)
        for (Eigen::Index t = 0; t < frames; ++t) {
            for (Eigen::Index d = 0; d < dims; ++d) {
                // Double accumulation of float inputs, as sptk delta does.
                double sum = 0.0;
                for (long j = 0; j < long(w.size()); ++j) {
                    if (w[std::size_t(j)] == 0.0) continue;
                    const Eigen::Index u = std::clamp<Eigen::Index>(t + j - half, 0, frames - 1);
                    sum += w[std::size_t(j)] * double(statics(d, u));
                }
                out(base + d, t) = float(sum);
            }
        }
    }
}

}  // namespace detail

Eigen::MatrixXf deltas(const Eigen::MatrixXf& statics, const std::vector<std::vector<double>>& windows) {
    Eigen::MatrixXf out(statics.rows() * Eigen::Index(windows.size()), statics.cols());
    detail::deltasInto(statics, windows, out);
    return out;
}

}  // namespace headmotion
