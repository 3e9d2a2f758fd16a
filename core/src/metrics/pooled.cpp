// Metrics pooled over stretches scored each on its own (pooled.h).
#include "headmotion/pooled.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>

#include "headmotion/error.h"

namespace headmotion {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const FrameMask& maskOf(const Stretch& s) {
    static const FrameMask all;
    return s.mask ? *s.mask : all;
}

void check(const char* metric, const std::vector<Stretch>& stretches, bool needX) {
    if (stretches.empty()) failInput(metric, "", "no stretches to pool");
    for (const Stretch& s : stretches)
        if (!s.truth || (needX && !s.x)) failInput(metric, "", "a stretch without its tracks");
}

// Each stretch's shifts; draw i uses the i-th of every stretch, up to the smallest count.
std::vector<std::vector<long>> shiftsOf(const std::vector<Stretch>& stretches, const MetricOptions& o, std::size_t& draws) {
    std::vector<std::vector<long>> out;
    draws = std::numeric_limits<std::size_t>::max();
    for (const Stretch& s : stretches) {
        out.push_back(chanceShifts(long(s.truth->cols()), o));
        draws = std::min(draws, out.back().size());
    }
    return out;
}

// Per draw, the mean over every window of every stretch of local CCA(a, b) where one of the two
// is the stretch's truth shifted by its i-th shift: shifted first (chance) or second (Table 1).
std::vector<double> pooledShifted(const std::vector<Stretch>& stretches, const std::vector<std::vector<long>>& shifts,
                                  std::size_t draws, bool chance, const MetricOptions& o) {
    MetricOptions one = o;
    one.bootstrap = 1;  // only the window scores are used
    const std::size_t S = stretches.size();
    std::vector<double> sum(draws * S, 0.0);
    std::vector<long> count(draws * S, 0);
    std::exception_ptr error;
#pragma omp parallel for schedule(dynamic)
    for (long j = 0; j < long(draws * S); ++j) {
        const std::size_t i = std::size_t(j) / S, k = std::size_t(j) % S;
        try {
            const Stretch& s = stretches[k];
            const Eigen::MatrixXd shifted = circularShift(*s.truth, shifts[k][i]);
            const LocalCcaSummary l = chance ? localCcaSummary(shifted, *s.truth, maskOf(s), one)
                                             : localCcaSummary(*s.x, shifted, maskOf(s), one);
            for (double v : l.windowScores) sum[std::size_t(j)] += v;
            count[std::size_t(j)] = long(l.windowScores.size());
        } catch (...) {
#pragma omp critical(headmotion_pooled_error)
            if (!error) error = std::current_exception();
        }
    }
    if (error) std::rethrow_exception(error);
    std::vector<double> out(draws, kNaN);
    for (std::size_t i = 0; i < draws; ++i) {
        double total = 0;
        long n = 0;
        for (std::size_t k = 0; k < S; ++k) total += sum[i * S + k], n += count[i * S + k];
        if (n > 0) out[i] = total / double(n);
    }
    return out;
}

double finiteMean(const std::vector<double>& v) {
    double s = 0;
    long n = 0;
    for (double x : v)
        if (std::isfinite(x)) s += x, ++n;
    return n ? s / double(n) : kNaN;
}

}  // namespace

LocalCcaSummary pooledLocalCca(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled local CCA", stretches, true);
    if (stretches.size() == 1) return localCcaSummary(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o);
    LocalCcaSummary out;
    MetricOptions one = o;
    one.bootstrap = 1;
    long offset = 0;
    for (const Stretch& s : stretches) {
        const LocalCcaSummary l = localCcaSummary(*s.x, *s.truth, maskOf(s), one);
        out.windowScores.insert(out.windowScores.end(), l.windowScores.begin(), l.windowScores.end());
        for (long w : l.windowStarts) out.windowStarts.push_back(w + offset);
        out.windowsSkipped += l.windowsSkipped;
        offset += long(s.truth->cols());
    }
    out.mean = out.windowScores.empty() ? kNaN
                                        : std::accumulate(out.windowScores.begin(), out.windowScores.end(), 0.0) / double(out.windowScores.size());
    const Interval iv = bootstrapInterval(out.windowScores, o.bootstrap, o.seed);
    out.low = iv.low;
    out.high = iv.high;
    return out;
}

ChanceDistribution pooledChance(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled chance", stretches, false);
    validateOptions(o);
    if (stretches.size() == 1) return chanceDistribution(*stretches[0].truth, maskOf(stretches[0]), o);
    std::size_t draws = 0;
    const auto shifts = shiftsOf(stretches, o, draws);
    ChanceDistribution c;
    c.shifts.assign(shifts.front().begin(), shifts.front().begin() + long(draws));
    c.values = pooledShifted(stretches, shifts, draws, true, o);
    c.mean = finiteMean(c.values);
    std::vector<double> finite;
    for (double v : c.values)
        if (std::isfinite(v)) finite.push_back(v);
    c.p95 = percentile(finite, 0.95);
    return c;
}

ChanceCorrected pooledChanceCorrected(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled chance-corrected local CCA", stretches, true);
    validateOptions(o);
    if (stretches.size() == 1) return chanceCorrectedLocalCca(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o);
    ChanceCorrected r;
    r.raw = pooledLocalCca(stretches, o).mean;
    std::size_t draws = 0;
    const auto shifts = shiftsOf(stretches, o, draws);
    r.shifts.assign(shifts.front().begin(), shifts.front().begin() + long(draws));
    r.shifted = pooledShifted(stretches, shifts, draws, false, o);
    r.shiftedMean = finiteMean(r.shifted);
    r.corrected = r.raw - r.shiftedMean;
    return r;
}

PredictionScore pooledScore(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled score", stretches, true);
    if (stretches.size() == 1) return scorePrediction(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o);
    Eigen::Index n = 0;
    for (const Stretch& s : stretches) n += s.truth->cols();
    Eigen::MatrixXd x(stretches.front().x->rows(), n), y(stretches.front().truth->rows(), n);
    FrameMask mask;
    Eigen::Index j = 0;
    for (const Stretch& s : stretches) {
        const Eigen::Index m = s.truth->cols();
        if (s.x->cols() != m || s.x->rows() != x.rows() || s.truth->rows() != y.rows())
            failInput("pooled score", "", "the stretches' tracks differ in shape");
        x.middleCols(j, m) = *s.x;
        y.middleCols(j, m) = *s.truth;
        const FrameMask& sm = maskOf(s);
        if (sm.empty()) mask.insert(mask.end(), std::size_t(m), uint8_t(1));
        else mask.insert(mask.end(), sm.begin(), sm.end());
        j += m;
    }
    PredictionScore r = scorePrediction(x, y, mask, o);  // NMSE and global CCA over every frame
    r.local = pooledLocalCca(stretches, o);
    r.localCca = r.local.mean;
    r.low = r.local.low;
    r.high = r.local.high;
    r.windows = int(r.local.windowScores.size());
    return r;
}

MotionSd pooledSd(const std::vector<Stretch>& stretches, double frameRate) {
    check("pooled SD", stretches, true);
    if (stretches.size() == 1) return sd(*stretches[0].x, maskOf(stretches[0]), frameRate);
    // The stretches side by side with a masked frame between two: no velocity pair spans a gap.
    Eigen::Index n = 0;
    for (const Stretch& s : stretches) n += s.x->cols() + 1;
    Eigen::MatrixXd track = Eigen::MatrixXd::Zero(stretches.front().x->rows(), n);
    FrameMask mask(std::size_t(n), 0);
    Eigen::Index j = 0;
    for (const Stretch& s : stretches) {
        const Eigen::Index m = s.x->cols();
        if (s.x->rows() != track.rows()) failInput("pooled SD", "", "the stretches' tracks differ in shape");
        track.middleCols(j, m) = *s.x;
        const FrameMask& sm = maskOf(s);
        for (Eigen::Index t = 0; t < m; ++t) mask[std::size_t(j + t)] = sm.empty() ? 1 : sm[std::size_t(t)];
        j += m + 1;
    }
    return sd(track, mask, frameRate);
}

}  // namespace headmotion
