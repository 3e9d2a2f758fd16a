// F0 tracking (NCCF candidates + Viterbi, after RAPT) and the F0+energy feature set.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "headmotion/features.h"
#include "internal.h"

namespace headmotion {
namespace {

struct Candidate {
    float lag;     // samples (fractional)
    float corr;    // NCCF at the peak
    float logLag;  // ln(lag), for the DP's |ln(f1/f2)| = |ln lag1 - ln lag2|
};

// Per-frame candidates in one flat array: frame t owns [offset[t], offset[t+1]).
struct CandidateLattice {
    std::vector<Candidate> cands;
    std::vector<int> offset;
    std::vector<float> peak;  // max NCCF of the frame over the lag range
};

CandidateLattice findCandidates(const Signal& s, const F0Config& c, const std::vector<uint8_t>& silent) {
    const int frames = frameCount(s.samples.size());
    const long n = long(s.samples.size());
    const double fs = double(s.rate);
    const int minLag = std::max(2, int(std::floor(fs / c.maxF0)));
    const int maxLag = std::max(minLag + 2, int(std::ceil(fs / c.minF0)));
    const int window = std::max(8, int(std::lround(c.windowSeconds * fs)));
    const int lo = minLag - 1, hi = maxLag + 1;  // one extra lag each side for interpolation
    const int span = window + hi;
    const int perFrame = std::max(1, c.maxCandidates);

    std::vector<Candidate> all(std::size_t(frames) * std::size_t(perFrame));
    std::vector<int> count(static_cast<std::size_t>(frames), 0);
    std::vector<float> peak(static_cast<std::size_t>(frames), 0.0f);
    const float* x = s.samples.data();
    // Frames at the 4 kHz rate are ~10^4 per take; one pass with per-thread scratch.
#pragma omp parallel
    {
        std::vector<double> buf(static_cast<std::size_t>(span)), r(static_cast<std::size_t>(hi) + 1),
            en(static_cast<std::size_t>(span) + 1);
        std::vector<Candidate> local;
        local.reserve(std::size_t(hi));
#pragma omp for schedule(static)
        for (int t = 0; t < frames; ++t) {
            if (silent[std::size_t(t)]) continue;
            const long start = long(t) * kFrameShift - span / 2;  // the span is centred on t*40
            for (int i = 0; i < span; ++i) {
                const long k = start + i;
                buf[std::size_t(i)] = (k >= 0 && k < n) ? double(x[k]) : 0.0;
            }
            // Remove the span's mean: a DC offset would correlate at every lag.
            double mean = 0.0;
            for (double v : buf) mean += v;
            mean /= span;
            for (double& v : buf) v -= mean;
            en[0] = 0.0;
            for (int i = 0; i < span; ++i) en[std::size_t(i) + 1] = en[std::size_t(i)] + buf[std::size_t(i)] * buf[std::size_t(i)];
            const double e0 = en[std::size_t(window)];
            // A small constant in the denominator (as RAPT) keeps near-silence from correlating.
            const double bias = 1e-10 + 1e-4 * e0;
            double best = 0.0;
            // Cross products for all lags at once: the inner loop runs over lags, which
            // vectorises (a dot-product reduction would not without -ffast-math).
            std::fill(r.begin(), r.end(), 0.0);
            double* rk = r.data();
            for (int j = 0; j < window; ++j) {
                const double aj = buf[std::size_t(j)];
                const double* b = buf.data() + j;
                for (int k = lo; k <= hi; ++k) rk[k] += aj * b[k];
            }
            for (int k = lo; k <= hi; ++k) {
                const double ek = en[std::size_t(k + window)] - en[std::size_t(k)];
                r[std::size_t(k)] /= std::sqrt(e0 * ek + bias * bias);
                if (k >= minLag && k <= maxLag) best = std::max(best, r[std::size_t(k)]);
            }
            peak[std::size_t(t)] = float(std::clamp(best, 0.0, 1.0));
            local.clear();
            for (int k = minLag; k <= maxLag; ++k) {
                const double y0 = r[std::size_t(k)], ym = r[std::size_t(k - 1)], yp = r[std::size_t(k + 1)];
                if (y0 < c.candidateThreshold || y0 < ym || y0 < yp) continue;
                // Parabolic interpolation: sub-sample lag matters at 4 kHz (1 sample ~ 5% at 220 Hz).
                const double den = ym - 2.0 * y0 + yp;
                double d = den < 0.0 ? 0.5 * (ym - yp) / den : 0.0;
                d = std::clamp(d, -0.5, 0.5);
                const double val = y0 - 0.25 * (ym - yp) * d;
                local.push_back({float(k + d), float(std::min(val, 1.0)), float(std::log(k + d))});
            }
            std::sort(local.begin(), local.end(), [](const Candidate& p, const Candidate& q) { return p.corr > q.corr; });
            const int m = std::min<int>(perFrame, int(local.size()));
            for (int i = 0; i < m; ++i) all[std::size_t(t) * std::size_t(perFrame) + std::size_t(i)] = local[std::size_t(i)];
            count[std::size_t(t)] = m;
        }
    }
    CandidateLattice lat;
    lat.offset.resize(std::size_t(frames) + 1, 0);
    for (int t = 0; t < frames; ++t) lat.offset[std::size_t(t) + 1] = lat.offset[std::size_t(t)] + count[std::size_t(t)];
    lat.cands.resize(std::size_t(lat.offset.back()));
    for (int t = 0; t < frames; ++t)
        std::copy_n(all.begin() + std::ptrdiff_t(t) * perFrame, count[std::size_t(t)],
                    lat.cands.begin() + lat.offset[std::size_t(t)]);
    lat.peak = std::move(peak);
    return lat;
}

}  // namespace

F0Track trackF0(const Signal& mono4k, const F0Config& c) {
    detail::requireAnalysisSignal(mono4k, "trackF0");
    if (!(c.minF0 > 0.0) || !(c.maxF0 > c.minF0) || c.maxF0 > mono4k.rate / 4.0)
        throw std::invalid_argument("trackF0: need 0 < minF0 < maxF0 <= rate/4");
    const int frames = frameCount(mono4k.samples.size());
    F0Track track;
    track.f0.assign(std::size_t(frames), 0.0f);
    track.voicing.assign(std::size_t(frames), 0.0f);
    if (frames == 0) return track;

    // Frame rms (dB) for the silence gate and RAPT's amplitude-ratio transition term.
    const std::vector<float> logE = detail::frameLogEnergy(mono4k, 32768.0, 1.0);
    std::vector<float> sorted(logE);
    const std::size_t q = std::min(sorted.size() - 1, std::size_t(0.99 * double(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(q), sorted.end());
    const double loudDb = 10.0 / std::log(10.0) * sorted[q];
    std::vector<uint8_t> silent(static_cast<std::size_t>(frames));
    for (int t = 0; t < frames; ++t)
        silent[std::size_t(t)] = 10.0 / std::log(10.0) * logE[std::size_t(t)] < loudDb - c.silenceDb;

    const CandidateLattice lat = findCandidates(mono4k, c, silent);
    const double maxLag = std::ceil(mono4k.rate / c.minF0);

    // Viterbi over states {unvoiced, candidates...}. cost[] holds the best path cost per state
    // of the current frame; back pointers per state in one flat array.
    std::vector<double> prevCost, cost;
    std::vector<int> back(lat.cands.size() + std::size_t(frames), -1);  // per frame: 1 + candidates
    std::vector<int> stateBase(static_cast<std::size_t>(frames) + 1);
    for (int t = 0; t <= frames; ++t) stateBase[std::size_t(t)] = lat.offset[std::size_t(t)] + t;
    auto localCost = [&](int t, int s) {
        if (s == 0) return c.voiceBias + double(lat.peak[std::size_t(t)]);
        const Candidate& k = lat.cands[std::size_t(lat.offset[std::size_t(t)] + s - 1)];
        return 1.0 - double(k.corr) * (1.0 - c.lagWeight * double(k.lag) / maxLag);
    };
    auto candidate = [&](int t, int s) -> const Candidate& {
        return lat.cands[std::size_t(lat.offset[std::size_t(t)] + s - 1)];
    };
    const int states0 = lat.offset[1] - lat.offset[0] + 1;
    prevCost.resize(std::size_t(states0));
    for (int s = 0; s < states0; ++s) prevCost[std::size_t(s)] = localCost(0, s);
    for (int t = 1; t < frames; ++t) {
        const int ns = lat.offset[std::size_t(t) + 1] - lat.offset[std::size_t(t)] + 1;
        const int ps = int(prevCost.size());
        // Energy ratio: onsets are cheap where energy rises, offsets where it falls.
        const double ratio = std::exp(0.5 * double(logE[std::size_t(t)] - logE[std::size_t(t) - 1]));
        const double onset = c.transitionCost + c.amplitudeWeight / std::max(ratio, 1e-3);
        const double offset = c.transitionCost + c.amplitudeWeight * std::min(ratio, 1e3);
        cost.assign(std::size_t(ns), std::numeric_limits<double>::infinity());
        int* bp = back.data() + stateBase[std::size_t(t)];
        for (int s = 0; s < ns; ++s) {
            double best = std::numeric_limits<double>::infinity();
            int arg = 0;
            const double ls = s > 0 ? double(candidate(t, s).logLag) : 0.0;
            for (int p = 0; p < ps; ++p) {
                double tr;
                if (s == 0) tr = p == 0 ? 0.0 : offset;
                else if (p == 0) tr = onset;
                else tr = c.freqWeight * std::abs(double(candidate(t - 1, p).logLag) - ls);
                const double v = prevCost[std::size_t(p)] + tr;
                if (v < best) { best = v; arg = p; }
            }
            cost[std::size_t(s)] = best + localCost(t, s);
            bp[s] = arg;
        }
        prevCost.swap(cost);
    }
    int s = int(std::min_element(prevCost.begin(), prevCost.end()) - prevCost.begin());
    for (int t = frames - 1; t >= 0; --t) {
        if (s > 0) track.f0[std::size_t(t)] = float(double(mono4k.rate) / double(candidate(t, s).lag));
        track.voicing[std::size_t(t)] = lat.peak[std::size_t(t)];
        if (t > 0) s = back[std::size_t(stateBase[std::size_t(t)] + s)];
    }
    return track;
}

Eigen::MatrixXf f0e6(const Signal& mono4k, const F0Config& config) {
    const F0Track track = trackF0(mono4k, config);
    const int frames = int(track.f0.size());
    std::vector<double> pitch(static_cast<std::size_t>(frames), 0.0);
    if (config.pitchFeature == F0Config::PitchFeature::VoicingProbability) {
        for (int t = 0; t < frames; ++t) pitch[std::size_t(t)] = track.voicing[std::size_t(t)];
    } else {
        // ln F0, linearly interpolated through unvoiced stretches and held at the ends, so the
        // moving average and deltas see a continuous contour instead of drops to 0.
        std::vector<int> voiced;
        for (int t = 0; t < frames; ++t)
            if (track.f0[std::size_t(t)] > 0.0f) voiced.push_back(t);
        if (!voiced.empty()) {
            auto lf0 = [&](int t) { return std::log(double(track.f0[std::size_t(t)])); };
            for (int t = 0; t < voiced.front(); ++t) pitch[std::size_t(t)] = lf0(voiced.front());
            for (int t = voiced.back(); t < frames; ++t) pitch[std::size_t(t)] = lf0(voiced.back());
            for (std::size_t i = 0; i + 1 < voiced.size(); ++i) {
                const int a = voiced[i], b = voiced[i + 1];
                for (int t = a; t < b; ++t)
                    pitch[std::size_t(t)] = lf0(a) + (lf0(b) - lf0(a)) * double(t - a) / double(b - a);
            }
        }
    }
    const std::vector<float> e = detail::frameLogEnergy(mono4k, MfccConfig{}.sampleScale, 1.0);
    std::vector<double> energy(e.begin(), e.end());
    pitch = detail::movingAverage(pitch, config.smoothFrames);
    energy = detail::movingAverage(energy, config.smoothFrames);
    Eigen::MatrixXf statics(2, frames);
    for (int t = 0; t < frames; ++t) {
        statics(0, t) = float(pitch[std::size_t(t)]);
        statics(1, t) = float(energy[std::size_t(t)]);
    }
    Eigen::MatrixXf out(6, frames);
    if (frames == 0) return out;  // the comma initialiser offsets an empty matrix's null pointer
    out << statics, deltas(statics, MfccConfig{}.deltaWindows);
    return out;
}

}  // namespace headmotion
