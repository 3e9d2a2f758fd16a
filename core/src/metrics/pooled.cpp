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

// The stretches' x, truth and masks laid end to end.
struct Joined {
    Eigen::MatrixXd x, y;
    FrameMask mask;
};
Joined joined(const char* metric, const std::vector<Stretch>& stretches) {
    Eigen::Index n = 0;
    for (const Stretch& s : stretches) n += s.truth->cols();
    Joined out{Eigen::MatrixXd(stretches.front().x->rows(), n), Eigen::MatrixXd(stretches.front().truth->rows(), n), {}};
    Eigen::Index j = 0;
    for (const Stretch& s : stretches) {
        const Eigen::Index m = s.truth->cols();
        if (s.x->cols() != m || s.x->rows() != out.x.rows() || s.truth->rows() != out.y.rows())
            failInput(metric, "", "the stretches' tracks differ in shape");
        out.x.middleCols(j, m) = *s.x;
        out.y.middleCols(j, m) = *s.truth;
        const FrameMask& sm = maskOf(s);
        if (sm.empty()) out.mask.insert(out.mask.end(), std::size_t(m), uint8_t(1));
        else out.mask.insert(out.mask.end(), sm.begin(), sm.end());
        j += m;
    }
    return out;
}

// fitLocalCcaPair of the training stretches laid end to end; with `shifts`, one of the two views
// is each stretch's truth circularly shifted by its shift: the first (chance) or the second
// (Table 1's feature against shifted motion).
LocalCcaPair fitOnTraining(const std::vector<Stretch>& training, const MetricOptions& o, const std::vector<long>* shifts = nullptr,
                           bool shiftFirst = true) {
    const char* name = "local CCA fit on the training split";
    check(name, training, true);
    if (!shifts) {
        const Joined j = joined(name, training);
        return fitLocalCcaPair(j.x, j.y, j.mask, o);
    }
    std::vector<Eigen::MatrixXd> shifted;
    shifted.reserve(training.size());
    std::vector<Stretch> views;
    for (std::size_t k = 0; k < training.size(); ++k) {
        const Stretch& s = training[k];
        shifted.push_back(circularShift(*s.truth, (*shifts)[k]));
        views.push_back(shiftFirst ? Stretch{&shifted.back(), s.truth, s.mask} : Stretch{s.x, &shifted.back(), s.mask});
    }
    const Joined j = joined(name, views);
    return fitLocalCcaPair(j.x, j.y, j.mask, o);
}

const std::vector<Stretch>& trainingOf(const Stretch& s) {
    if (!s.training || s.training->empty())
        failInput("local CCA", "fit", "'train' fits on the training split, and a scored stretch has none");
    return *s.training;
}

// Under kTrain, each stretch's pair (one fit per training list); empty otherwise.
std::vector<LocalCcaPair> trainedPairs(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    std::vector<LocalCcaPair> pairs;
    if (o.fit != LocalCcaFit::kTrain) return pairs;
    std::vector<const std::vector<Stretch>*> fitted;
    std::vector<std::size_t> index;
    for (const Stretch& s : stretches) {
        const std::vector<Stretch>* t = &trainingOf(s);
        const auto it = std::find(fitted.begin(), fitted.end(), t);
        if (it != fitted.end()) {
            pairs.push_back(pairs[index[std::size_t(it - fitted.begin())]]);
            continue;
        }
        fitted.push_back(t);
        index.push_back(pairs.size());
        pairs.push_back(fitOnTraining(*t, o));
    }
    return pairs;
}

// Under kTrain, draw i's pair for each scored stretch, fitted on its training list's i-th
// shifts (draws shrinks to the training lists' counts); empty otherwise.
std::vector<std::vector<LocalCcaPair>> shiftedPairs(const std::vector<Stretch>& stretches, const MetricOptions& o, bool chance,
                                                    std::size_t& draws) {
    std::vector<std::vector<LocalCcaPair>> pairs;  // [stretch][draw]
    if (o.fit != LocalCcaFit::kTrain) return pairs;
    std::vector<const std::vector<Stretch>*> lists;
    std::vector<std::vector<Stretch>> shiftable;  // each list's stretches long enough to shift
    std::vector<std::vector<std::vector<long>>> listShifts;
    for (const Stretch& s : stretches) {
        const std::vector<Stretch>* t = &trainingOf(s);
        if (std::find(lists.begin(), lists.end(), t) != lists.end()) continue;
        lists.push_back(t);
        shiftable.emplace_back();
        for (const Stretch& piece : *t)
            if (piece.truth->cols() >= 2L * o.window) shiftable.back().push_back(piece);
        if (shiftable.back().empty())
            failInput("chance", "fit", "'train' needs a training stretch of at least two windows (" + std::to_string(2L * o.window) +
                                           " frames) to shift, and there is none");
        std::size_t n = 0;
        listShifts.push_back(shiftsOf(shiftable.back(), o, n));
        draws = std::min(draws, n);
    }
    std::vector<std::vector<LocalCcaPair>> byList(lists.size(), std::vector<LocalCcaPair>(draws));
    std::exception_ptr error;
#pragma omp parallel for schedule(dynamic)
    for (long j = 0; j < long(lists.size() * draws); ++j) {
        const std::size_t l = std::size_t(j) / draws, i = std::size_t(j) % draws;
        try {
            std::vector<long> shift;
            for (const auto& perStretch : listShifts[l]) shift.push_back(perStretch[i]);
            byList[l][i] = fitOnTraining(shiftable[l], o, &shift, chance);
        } catch (...) {
#pragma omp critical(headmotion_pooled_error)
            if (!error) error = std::current_exception();
        }
    }
    if (error) std::rethrow_exception(error);
    for (const Stretch& s : stretches)
        pairs.push_back(byList[std::size_t(std::find(lists.begin(), lists.end(), s.training) - lists.begin())]);
    return pairs;
}

// Per draw, the mean over every window of every stretch of local CCA(a, b) where one of the two
// is the stretch's truth shifted by its i-th shift: shifted first (chance) or second (Table 1).
// `pairs` (kTrain): [stretch][draw] the pair each applies.
std::vector<double> pooledShifted(const std::vector<Stretch>& stretches, const std::vector<std::vector<long>>& shifts,
                                  std::size_t draws, bool chance, const MetricOptions& o,
                                  const std::vector<std::vector<LocalCcaPair>>& pairs) {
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
            const LocalCcaPair* pair = pairs.empty() ? nullptr : &pairs[k][i];
            const LocalCcaSummary l = chance ? localCcaSummary(shifted, *s.truth, maskOf(s), one, pair)
                                             : localCcaSummary(*s.x, shifted, maskOf(s), one, pair);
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

// Draw i's values of every stretch, shifted first (chance) or second (Table 1); c.shifts are the
// first stretch's.
std::vector<double> shiftedDraws(const std::vector<Stretch>& stretches, const MetricOptions& o, bool chance, std::vector<long>& first) {
    std::size_t draws = 0;
    const auto shifts = shiftsOf(stretches, o, draws);
    const auto pairs = shiftedPairs(stretches, o, chance, draws);
    first.assign(shifts.front().begin(), shifts.front().begin() + long(draws));
    return pooledShifted(stretches, shifts, draws, chance, o, pairs);
}

}  // namespace

LocalCcaPair fitLocalCcaPair(const std::vector<Stretch>& training, const MetricOptions& o) { return fitOnTraining(training, o); }

LocalCcaSummary pooledLocalCca(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled local CCA", stretches, true);
    const std::vector<LocalCcaPair> pairs = trainedPairs(stretches, o);
    auto pairOf = [&](std::size_t k) { return pairs.empty() ? nullptr : &pairs[k]; };
    if (stretches.size() == 1) return localCcaSummary(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o, pairOf(0));
    LocalCcaSummary out;
    MetricOptions one = o;
    one.bootstrap = 1;
    long offset = 0;
    for (std::size_t k = 0; k < stretches.size(); ++k) {
        const Stretch& s = stretches[k];
        const LocalCcaSummary l = localCcaSummary(*s.x, *s.truth, maskOf(s), one, pairOf(k));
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
    if (stretches.size() == 1 && o.fit != LocalCcaFit::kTrain) return chanceDistribution(*stretches[0].truth, maskOf(stretches[0]), o);
    ChanceDistribution c;
    c.values = shiftedDraws(stretches, o, true, c.shifts);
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
    if (stretches.size() == 1 && o.fit != LocalCcaFit::kTrain)
        return chanceCorrectedLocalCca(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o);
    ChanceCorrected r;
    r.raw = pooledLocalCca(stretches, o).mean;
    r.shifted = shiftedDraws(stretches, o, false, r.shifts);
    r.shiftedMean = finiteMean(r.shifted);
    r.corrected = r.raw - r.shiftedMean;
    return r;
}

PredictionScore pooledScore(const std::vector<Stretch>& stretches, const MetricOptions& o) {
    check("pooled score", stretches, true);
    if (stretches.size() == 1 && o.fit != LocalCcaFit::kTrain)
        return scorePrediction(*stretches[0].x, *stretches[0].truth, maskOf(stretches[0]), o);
    const Joined j = joined("pooled score", stretches);
    PredictionScore r;
    r.nmse = nmse(j.x, j.y, j.mask).mean;  // NMSE and global CCA over every frame
    r.globalCca = globalCca(j.x, j.y, j.mask, o.reg);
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
