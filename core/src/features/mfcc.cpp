// SPTK 3.9-compatible MFCC and the mel filter-bank features.
//
// Everything SPTK does per frame up to the log filterbank is linear in the frame (pre-emphasis,
// window, DFT), so it is folded into one precomputed (2*63) x 100 matrix and applied to blocks
// of frames with a matrix product; the magnitude, the sparse filterbank and the log follow, and
// the DCT + lifter is another small matrix. Computed in double, like SPTK, and in blocks of
// frames that fit in cache, in parallel over blocks; nothing is allocated per frame.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "headmotion/features.h"
#include "internal.h"

namespace headmotion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr Eigen::Index kBlockFrames = 512;

// What the per-frame pipeline needs, built once per call.
struct MelAnalysis {
    Eigen::MatrixXd spectrum;    // 2*bins x 100: rows 0..bins-1 real, bins..2*bins-1 imaginary
    Eigen::MatrixXd filterbank;  // channels x bins
    Eigen::MatrixXd cepstrum;    // order x channels: DCT rows 1..order with the lifter
    Eigen::Index bins = 0;
    double floor = 1.0;
    double scale = 1.0;
};

double melOf(double hz) { return 1127.01048 * std::log(hz / 700.0 + 1.0); }

MelAnalysis buildAnalysis(const MfccConfig& config, int channels, bool withCepstrum) {
    if (channels < 1 || channels > 1000) throw std::invalid_argument("mfcc: channels must be in 1..1000");
    if (config.order < 1 || config.order >= channels)
        throw std::invalid_argument("mfcc: order must be in 1..channels-1");
    int fftLength = config.fftLength;
    if (fftLength == 0) {
        fftLength = 2;
        while (fftLength <= kFrameLength) fftLength *= 2;  // SPTK: 2^n with l < 2^n
    }
    if (fftLength < kFrameLength || fftLength > (1 << 16) || (fftLength & (fftLength - 1)) != 0)
        throw std::invalid_argument("mfcc: fftLength must be a power of two >= 100");

    MelAnalysis a;
    a.floor = config.floor;
    a.scale = config.sampleScale;
    const int half = fftLength / 2;
    a.bins = half - 1;  // SPTK uses bins 1 .. L/2-1

    // Pre-emphasis (restarted per frame, y0 = (1-a) x0) and the window as one 100x100 matrix.
    Eigen::MatrixXd preWindow = Eigen::MatrixXd::Zero(kFrameLength, kFrameLength);
    for (int i = 0; i < kFrameLength; ++i) {
        const double w = config.hamming ? 0.54 - 0.46 * std::cos(2.0 * kPi * i / (kFrameLength - 1)) : 1.0;
        if (i == 0) {
            preWindow(0, 0) = w * (1.0 - config.preEmphasis);
        } else {
            preWindow(i, i) = w;
            preWindow(i, i - 1) = -w * config.preEmphasis;
        }
    }
    Eigen::MatrixXd dft(2 * a.bins, kFrameLength);
    for (Eigen::Index k = 1; k <= a.bins; ++k)
        for (int i = 0; i < kFrameLength; ++i) {
            // Exact phase reduction keeps the table accurate to the last bit.
            const double phase = 2.0 * kPi * double((k * i) % fftLength) / fftLength;
            dft(k - 1, i) = std::cos(phase);
            dft(a.bins + k - 1, i) = -std::sin(phase);
        }
    a.spectrum = dft * preWindow;

    // SPTK's filterbank (_mfcc.c fbank): channel edges at (j+1)/(n+1) of mel(fs/2); bin k
    // (frequency k/half * fs/2) lies between edges chan-1 and chan and is shared between
    // channels chan (weight w) and chan+1 (weight 1-w), channels numbered 1..n.
    const double fs = double(kAnalysisRate);
    const double maxMel = melOf(fs / 2.0);
    std::vector<double> edge(static_cast<std::size_t>(channels) + 1);
    for (int j = 0; j <= channels; ++j) edge[std::size_t(j)] = double(j + 1) / double(channels + 1) * maxMel;
    a.filterbank = Eigen::MatrixXd::Zero(channels, a.bins);
    int chan = 0;
    for (Eigen::Index k = 1; k <= a.bins; ++k) {
        const double kMel = melOf(double(k) / double(half) * (fs / 2.0));
        while (chan <= channels && edge[std::size_t(chan)] < kMel) ++chan;
        const double w = (edge[std::size_t(chan)] - kMel) / edge[0];
        if (chan > 0) a.filterbank(chan - 1, k - 1) += w;
        if (chan < channels) a.filterbank(chan, k - 1) += 1.0 - w;
    }

    if (withCepstrum) {
        // Orthonormal DCT-II, coefficients 1..order, times SPTK's lifter 1 + (L/2) sin(pi k / L).
        a.cepstrum.resize(config.order, channels);
        for (int k = 1; k <= config.order; ++k) {
            const double lift = config.lifter > 0 ? 1.0 + config.lifter / 2.0 * std::sin(kPi * k / config.lifter) : 1.0;
            for (int i = 0; i < channels; ++i)
                a.cepstrum(k - 1, i) = lift * std::sqrt(2.0 / channels) * std::cos(kPi * k * (i + 0.5) / channels);
        }
    }
    return a;
}

// Runs the analysis on every frame; `emit(block first frame, log channels (channels x B))`
// receives each block's log filterbank. Frames are scaled by a.scale first.
template <class Emit>
void forEachBlock(const Signal& mono4k, const MelAnalysis& a, Emit emit) {
    const int frames = frameCount(mono4k.samples.size());
    const long n = long(mono4k.samples.size());
    const float* s = mono4k.samples.data();
    const Eigen::Index blocks = (frames + kBlockFrames - 1) / kBlockFrames;
    const Eigen::Index channels = a.filterbank.rows();
#pragma omp parallel
    {
        Eigen::MatrixXd x(kFrameLength, kBlockFrames), spec(2 * a.bins, kBlockFrames);
        Eigen::MatrixXd mag(a.bins, kBlockFrames), logfb(channels, kBlockFrames);
#pragma omp for schedule(dynamic, 4)
        for (Eigen::Index b = 0; b < blocks; ++b) {
            const Eigen::Index first = b * kBlockFrames;
            const Eigen::Index count = std::min<Eigen::Index>(kBlockFrames, frames - first);
            for (Eigen::Index j = 0; j < count; ++j) {
                const long start = long(first + j) * kFrameShift - kFrameLength / 2;
                double* col = x.col(j).data();
                if (start >= 0 && start + kFrameLength <= n) {
                    for (int i = 0; i < kFrameLength; ++i) col[i] = double(s[start + i]) * a.scale;
                } else {
                    for (int i = 0; i < kFrameLength; ++i) {
                        const long k = start + i;
                        col[i] = (k >= 0 && k < n) ? double(s[k]) * a.scale : 0.0;
                    }
                }
            }
            auto xb = x.leftCols(count);
            auto sb = spec.leftCols(count);
            auto mb = mag.leftCols(count);
            auto lb = logfb.leftCols(count);
            sb.noalias() = a.spectrum * xb;
            mb = (sb.topRows(a.bins).array().square() + sb.bottomRows(a.bins).array().square()).sqrt();
            lb.noalias() = a.filterbank * mb;
            lb = lb.array().max(a.floor).log();
            emit(first, lb);
        }
    }
}

}  // namespace

// Writes the (order + 1) static rows into the top of `out` (frames columns, allocated by the
// caller so mfcc39 fills one matrix instead of concatenating copies).
static void mfccStaticInto(const Signal& mono4k, const MfccConfig& config, Eigen::MatrixXf& out) {
    if (out.cols() == 0) return;  // row() of an empty matrix offsets a null pointer
    const MelAnalysis a = buildAnalysis(config, config.channels, true);
    forEachBlock(mono4k, a, [&](Eigen::Index first, const auto& logfb) {
        out.block(0, first, config.order, logfb.cols()).noalias() = (a.cepstrum * logfb).template cast<float>();
    });
    const std::vector<float> energy = detail::frameLogEnergy(mono4k, config.sampleScale, config.energyFloor);
    out.row(config.order) = Eigen::Map<const Eigen::RowVectorXf>(energy.data(), Eigen::Index(energy.size()));
}

Eigen::MatrixXf mfccStatic(const Signal& mono4k, const MfccConfig& config) {
    detail::requireAnalysisSignal(mono4k, "mfcc");
    Eigen::MatrixXf out(config.order + 1, frameCount(mono4k.samples.size()));
    mfccStaticInto(mono4k, config, out);
    return out;
}

Eigen::MatrixXf mfcc39(const Signal& mono4k, const MfccConfig& config) {
    detail::requireAnalysisSignal(mono4k, "mfcc");
    const Eigen::Index statics = config.order + 1;
    Eigen::MatrixXf out(statics * Eigen::Index(1 + config.deltaWindows.size()), frameCount(mono4k.samples.size()));
    mfccStaticInto(mono4k, config, out);
    if (out.cols() == 0) return out;
    detail::deltasInto(out.topRows(statics), config.deltaWindows, out.bottomRows(out.rows() - statics));
    return out;
}

Eigen::MatrixXf fbank27(const Signal& mono4k, const MfccConfig& config) {
    detail::requireAnalysisSignal(mono4k, "fbank");
    constexpr int kChannels = 26;
    const MelAnalysis a = buildAnalysis(config, kChannels, false);
    const int frames = frameCount(mono4k.samples.size());
    Eigen::MatrixXf out(kChannels + 1, frames);
    if (frames == 0) return out;  // row() of an empty matrix offsets a null pointer
    forEachBlock(mono4k, a, [&](Eigen::Index first, const auto& logfb) {
        out.block(0, first, kChannels, logfb.cols()) = logfb.template cast<float>();
    });
    const std::vector<float> energy = detail::frameLogEnergy(mono4k, config.sampleScale, config.energyFloor);
    out.row(kChannels) = Eigen::Map<const Eigen::RowVectorXf>(energy.data(), frames);
    return out;
}

}  // namespace headmotion
