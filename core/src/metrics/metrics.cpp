// The paper's objective metrics and their statistics; definitions are in metrics.h.
#include "headmotion/metrics.h"

#include "headmotion/cca.h"
#include "headmotion/error.h"
#include "headmotion/seed.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

namespace headmotion {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr long kMaxFrames = 1L << 31;  // larger inputs are not motion tracks, refuse them

void checkMask(const char* metric, const FrameMask& mask, Eigen::Index frames) {
    if (!mask.empty() && static_cast<Eigen::Index>(mask.size()) != frames)
        failInput(metric, "mask", "has " + std::to_string(mask.size()) + " entries for " + std::to_string(frames) + " frames");
}

bool used(const FrameMask& mask, Eigen::Index t) { return mask.empty() || mask[static_cast<size_t>(t)] != 0; }

void checkFinite(const char* metric, const char* what, const Eigen::MatrixXd& m, const FrameMask& mask) {
    for (Eigen::Index t = 0; t < m.cols(); ++t)
        if (used(mask, t) && !m.col(t).allFinite())
            failInput(metric, atFrame(t), std::string(what) + " is not finite");
}

// The metrics' streams under seed.h's rule.
constexpr uint64_t kBootstrapTag = 0xB0075;
constexpr uint64_t kChanceShiftTag = 0x5A1F7;

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return kNaN;
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const double frac = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] + frac * (v[i + 1] - v[i]) : v[i];
}

std::string formatDouble(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// localCca with our options; the mask converted to what cca.h takes. Under kSequence the pair is
// fitted here on the masked frames, under kTrain `pair` is required.
LocalCcaResult runLocalCca(const char* metric, const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                           const FrameMask& mask, const MetricOptions& o, const LocalCcaPair* pair = nullptr) {
    if (x.cols() != y.cols())
        failInput(metric, "", "the two views have " + std::to_string(x.cols()) + " and " + std::to_string(y.cols()) + " frames");
    if (x.rows() < 1 || y.rows() < 1) failInput(metric, "", "a view has no dimensions");
    checkMask(metric, mask, x.cols());
    checkFinite(metric, "the first view", x, mask);
    checkFinite(metric, "the second view", y, mask);
    const int components = static_cast<int>(std::min<Eigen::Index>({o.components, x.rows(), y.rows()}));
    LocalCcaOptions lo;
    lo.window = o.window;
    lo.hop = o.hop;
    lo.components = components;
    lo.reg = o.reg;
    std::vector<bool> m;
    if (!mask.empty()) {
        m.assign(mask.begin(), mask.end());
        lo.mask = &m;
    }
    CcaResult projection;
    if (o.fit == LocalCcaFit::kTrain && !pair)
        failInput(metric, "fit", "'train' scores with a pair fitted on the training split, and none was given");
    if (o.fit != LocalCcaFit::kWindow) {
        const LocalCcaPair fitted = pair ? LocalCcaPair{} : fitLocalCcaPair(x, y, mask, o);
        const LocalCcaPair& p = pair ? *pair : fitted;
        projection.xWeights = p.xWeights;
        projection.yWeights = p.yWeights;
        lo.projection = &projection;
    }
    try {
        return localCca(x, y, lo);
    } catch (const std::invalid_argument& e) {
        failInput(metric, "", e.what());
    }
}

void refuseTrainFit(const char* metric, const MetricOptions& o) {
    if (o.fit == LocalCcaFit::kTrain)
        failInput(metric, "fit", "'train' needs the training split's shifts too: score through pooled.h");
}

// Mean local CCA of (fixed, shift(moving)) or (shift(moving), fixed) for every shift. Shifts are
// independent, so they run in parallel; each result lands in its own slot, so the numbers do
// not depend on the thread count. An exception in a worker is rethrown after the loop.
std::vector<double> shiftedScores(const char* metric, const Eigen::MatrixXd& fixed, const Eigen::MatrixXd& moving,
                                  bool movingFirst, const std::vector<long>& shifts, const FrameMask& mask,
                                  const MetricOptions& o) {
    std::vector<double> out(shifts.size(), kNaN);
    std::exception_ptr error;
#pragma omp parallel for schedule(dynamic)
    for (long i = 0; i < static_cast<long>(shifts.size()); ++i) {
        try {
            const Eigen::MatrixXd shifted = circularShift(moving, shifts[static_cast<size_t>(i)]);
            const LocalCcaResult l = movingFirst ? runLocalCca(metric, shifted, fixed, mask, o)
                                                 : runLocalCca(metric, fixed, shifted, mask, o);
            out[static_cast<size_t>(i)] = l.scores.empty() ? kNaN : l.mean;
        } catch (...) {
#pragma omp critical(headmotion_metrics_error)
            if (!error) error = std::current_exception();
        }
    }
    if (error) std::rethrow_exception(error);
    return out;
}

}  // namespace

namespace {
struct FitText {
    const char* name;
    const char* meaning;
};
FitText fitText(LocalCcaFit fit) {
    switch (fit) {
        case LocalCcaFit::kWindow: return {"window", "a CCA refitted in every window"};
        case LocalCcaFit::kSequence: return {"sequence", "the canonical pair fitted once per scored stretch, signed r per window"};
        case LocalCcaFit::kTrain: return {"train", "the canonical pair fitted on the training split, signed r per window"};
    }
    return {"?", ""};
}
}  // namespace

const char* localCcaFitName(LocalCcaFit fit) { return fitText(fit).name; }
const char* localCcaFitMeaning(LocalCcaFit fit) { return fitText(fit).meaning; }

LocalCcaFit parseLocalCcaFit(const std::string& text, const std::string& where) {
    for (LocalCcaFit f : kLocalCcaFits)
        if (text == localCcaFitName(f)) return f;
    failInput(where, "", "unknown local CCA fit '" + text + "' (window, sequence or train)");
}

LocalCcaPair fitLocalCcaPair(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask, const MetricOptions& o) {
    const char* name = "local CCA pair";
    if (x.cols() != y.cols())
        failInput(name, "", "the two views have " + std::to_string(x.cols()) + " and " + std::to_string(y.cols()) + " frames");
    checkMask(name, mask, x.cols());
    checkFinite(name, "the first view", x, mask);
    checkFinite(name, "the second view", y, mask);
    Eigen::Index n = 0;
    for (Eigen::Index t = 0; t < x.cols(); ++t) n += used(mask, t);
    if (n < x.rows() + y.rows() + 2)
        failInput(name, "", std::to_string(n) + " frames are too few to fit a " + std::to_string(x.rows()) + "×" +
                                std::to_string(y.rows()) + " canonical pair");
    Eigen::MatrixXd a(x.rows(), n), b(y.rows(), n);
    for (Eigen::Index t = 0, j = 0; t < x.cols(); ++t)
        if (used(mask, t)) a.col(j) = x.col(t), b.col(j++) = y.col(t);
    const int components = static_cast<int>(std::min<Eigen::Index>({o.components, x.rows(), y.rows()}));
    const CcaResult r = cca(a, b, components, o.reg);
    return {r.xWeights, r.yWeights};
}

void validateOptions(const MetricOptions& o) {
    const char* name = "metric options";
    if (o.fit != LocalCcaFit::kWindow && o.fit != LocalCcaFit::kSequence && o.fit != LocalCcaFit::kTrain)
        failInput(name, "fit", "is not window, sequence or train");
    if (o.window < 2 || o.window > 1'000'000) failInput(name, "window", "must be in 2..1000000, got " + std::to_string(o.window));
    if (o.hop < 1 || o.hop > 1'000'000) failInput(name, "hop", "must be in 1..1000000, got " + std::to_string(o.hop));
    if (o.components < 1 || o.components > 1000)
        failInput(name, "components", "must be in 1..1000, got " + std::to_string(o.components));
    if (!std::isfinite(o.reg) || o.reg < 0) failInput(name, "reg", "must be finite and ≥ 0, got " + formatDouble(o.reg));
    if (o.bootstrap < 1 || o.bootstrap > 1'000'000)
        failInput(name, "bootstrap", "must be in 1..1000000, got " + std::to_string(o.bootstrap));
    if (o.shifts < 1 || o.shifts > 100'000) failInput(name, "shifts", "must be in 1..100000, got " + std::to_string(o.shifts));
    if (!std::isfinite(o.frameRate) || o.frameRate <= 0)
        failInput(name, "frameRate", "must be positive, got " + formatDouble(o.frameRate));
}

// What a window's score is under o.fit, for describeOptions.
std::string fitDescription(const MetricOptions& o) {
    const std::string pairs = o.components == 1 ? "the first canonical pair" : "the first " + std::to_string(o.components) + " canonical pairs";
    switch (o.fit) {
        case LocalCcaFit::kWindow:
            return "(fit 'window') " + std::string(o.components == 1 ? "the first canonical correlation"
                                                                     : "mean of the first " + std::to_string(o.components) +
                                                                           " canonical correlations") +
                   " of a CCA refitted in the window";
        case LocalCcaFit::kSequence:
            return "(fit 'sequence') the signed Pearson r, in the window, of the two signals projected on " + pairs +
                   " fitted once on the whole scored stretch (a take or piece, its speaking frames)";
        case LocalCcaFit::kTrain:
            return "(fit 'train') the signed Pearson r, in the window, of the two signals projected on " + pairs +
                   " fitted on the training split (each system's training predictions against the truth; a feature"
                   " against the motion for Table 1) and applied unchanged, so the score is out of sample";
    }
    return "";
}

std::string describeOptions(const MetricOptions& o) {
    std::ostringstream s;
    s << "Local CCA: windows of " << o.window << " frames (" << formatDouble(o.window / o.frameRate) << " s at "
      << formatDouble(o.frameRate) << " Hz) every " << o.hop << " frames"
      << (o.hop == o.window ? " (non-overlapping)" : o.hop < o.window ? " (overlapping)" : " (with gaps)")
      << "; score per window = " << fitDescription(o)
      << "; ridge " << formatDouble(o.reg)
      << " x trace(C)/d added to each covariance; only evaluated (speaking) frames enter a window, windows with"
         " too few are skipped; reported as the mean over windows with a 95 % percentile bootstrap interval ("
      << o.bootstrap << " resamples of the window scores). Chance: local CCA between the ground truth and "
      << o.shifts << " circular shifts of it, each shift between " << o.window
      << " frames and N - " << o.window
      << " so no window meets its true time; reported as mean and 95th percentile; p = (1 + #chance >= score) / (1 + "
      << o.shifts << "). Chance-corrected local CCA (Table 1) = local CCA(feature, motion) - mean local CCA(feature,"
         " shifted motion) over the same shifts, removing the upward bias of per-window CCA with high-dimensional"
         " features. Random seed " << o.seed << ".";
    return s.str();
}

std::vector<std::pair<std::string, std::string>> optionPairs(const MetricOptions& o) {
    return {{"local_cca_fit", localCcaFitName(o.fit)},
            {"window", std::to_string(o.window)},
            {"hop", std::to_string(o.hop)},
            {"components", std::to_string(o.components)},
            {"reg", formatDouble(o.reg)},
            {"bootstrap", std::to_string(o.bootstrap)},
            {"shifts", std::to_string(o.shifts)},
            {"seed", std::to_string(o.seed)},
            {"frame_rate", formatDouble(o.frameRate)},
            {"interval", "95% percentile bootstrap over windows"},
            {"chance_shift_range", "[window, N - window]"}};
}

Nmse nmse(const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& truth, const FrameMask& mask) {
    const char* name = "nmse";
    if (prediction.rows() != truth.rows() || prediction.cols() != truth.cols())
        failInput(name, "", "prediction is " + std::to_string(prediction.rows()) + "x" + std::to_string(prediction.cols()) +
                                ", ground truth " + std::to_string(truth.rows()) + "x" + std::to_string(truth.cols()));
    if (truth.rows() < 1) failInput(name, "", "no axes");
    checkMask(name, mask, truth.cols());
    checkFinite(name, "prediction", prediction, mask);
    checkFinite(name, "ground truth", truth, mask);
    Nmse r;
    const Eigen::Index D = truth.rows();
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(D), mse = Eigen::VectorXd::Zero(D);
    for (Eigen::Index t = 0; t < truth.cols(); ++t)
        if (used(mask, t)) {
            sum += truth.col(t);
            mse += (prediction.col(t) - truth.col(t)).array().square().matrix();
            ++r.frames;
        }
    if (r.frames == 0) failInput(name, "mask", "selects no frames");
    const Eigen::VectorXd mean = sum / static_cast<double>(r.frames);
    Eigen::VectorXd var = Eigen::VectorXd::Zero(D);  // two passes: exact for offset data
    for (Eigen::Index t = 0; t < truth.cols(); ++t)
        if (used(mask, t)) var += (truth.col(t) - mean).array().square().matrix();
    var /= static_cast<double>(r.frames);
    mse /= static_cast<double>(r.frames);
    r.perAxis.resize(D);
    for (Eigen::Index d = 0; d < D; ++d) {
        // A (numerically) constant truth axis has no scale to normalise by: NaN, not a huge number.
        const double scale = std::max(1.0, mean(d) * mean(d));
        r.perAxis(d) = var(d) > 1e-24 * scale ? mse(d) / var(d) : kNaN;
    }
    r.mean = r.perAxis.mean();
    return r;
}

MotionSd sd(const Eigen::MatrixXd& track, const FrameMask& mask, double frameRate) {
    const char* name = "sd";
    if (!std::isfinite(frameRate) || frameRate <= 0) failInput(name, "frameRate", "must be positive");
    if (track.rows() < 1) failInput(name, "", "no axes");
    checkMask(name, mask, track.cols());
    checkFinite(name, "track", track, mask);
    const Eigen::Index D = track.rows();
    MotionSd r;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(D), vsum = Eigen::VectorXd::Zero(D);
    for (Eigen::Index t = 0; t < track.cols(); ++t) {
        if (!used(mask, t)) continue;
        sum += track.col(t);
        ++r.frames;
        if (t + 1 < track.cols() && used(mask, t + 1)) {
            vsum += (track.col(t + 1) - track.col(t)) * frameRate;
            ++r.velocityPairs;
        }
    }
    if (r.frames == 0) failInput(name, "mask", "selects no frames");
    const Eigen::VectorXd mean = sum / static_cast<double>(r.frames);
    const Eigen::VectorXd vmean = r.velocityPairs ? Eigen::VectorXd(vsum / static_cast<double>(r.velocityPairs))
                                                  : Eigen::VectorXd::Zero(D);
    Eigen::VectorXd var = Eigen::VectorXd::Zero(D), vvar = Eigen::VectorXd::Zero(D);
    for (Eigen::Index t = 0; t < track.cols(); ++t) {
        if (!used(mask, t)) continue;
        var += (track.col(t) - mean).array().square().matrix();
        if (t + 1 < track.cols() && used(mask, t + 1))
            vvar += ((track.col(t + 1) - track.col(t)) * frameRate - vmean).array().square().matrix();
    }
    r.sd = (var / static_cast<double>(r.frames)).array().sqrt().matrix();
    r.sdVelocity = r.velocityPairs ? Eigen::VectorXd((vvar / static_cast<double>(r.velocityPairs)).array().sqrt().matrix())
                                   : Eigen::VectorXd::Constant(D, kNaN);
    return r;
}

Interval bootstrapInterval(const std::vector<double>& values, int resamples, uint64_t seed, double level) {
    if (resamples < 1 || resamples > 10'000'000) failInput("bootstrap", "resamples", "must be in 1..10000000");
    if (!(level > 0 && level < 1)) failInput("bootstrap", "level", "must be in (0, 1)");
    std::vector<double> v;
    for (double x : values)
        if (!std::isnan(x)) v.push_back(x);
    if (v.empty()) return {kNaN, kNaN};
    if (v.size() == 1) return {v[0], v[0]};
    Rng rng(seed, kBootstrapTag);
    std::vector<double> means(static_cast<size_t>(resamples));
    for (double& m : means) {
        double s = 0;
        for (size_t i = 0; i < v.size(); ++i) s += v[rng.uniformBelow(v.size())];
        m = s / static_cast<double>(v.size());
    }
    return {quantile(means, (1 - level) / 2), quantile(means, (1 + level) / 2)};
}

LocalCcaSummary localCcaSummary(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask,
                                const MetricOptions& options, const LocalCcaPair* pair) {
    validateOptions(options);
    const LocalCcaResult l = runLocalCca("local CCA", x, y, mask, options, pair);
    LocalCcaSummary s;
    s.windowScores = l.scores;
    s.windowStarts = l.windowStarts;
    s.windowsSkipped = l.windowsSkipped;
    s.mean = l.scores.empty() ? kNaN : l.mean;
    const Interval iv = bootstrapInterval(l.scores, options.bootstrap, options.seed);
    s.low = iv.low;
    s.high = iv.high;
    return s;
}

Eigen::MatrixXd circularShift(const Eigen::MatrixXd& track, long shift) {
    const Eigen::Index N = track.cols();
    Eigen::MatrixXd out(track.rows(), N);
    if (N == 0) return out;
    const long s = ((shift % N) + N) % N;
    // out[:, t] = track[:, t - s]: the last s frames wrap round to the front.
    out.rightCols(N - s) = track.leftCols(N - s);
    out.leftCols(s) = track.rightCols(s);
    return out;
}

std::vector<long> chanceShifts(long frames, const MetricOptions& o) {
    validateOptions(o);
    if (frames < 0 || frames > kMaxFrames) failInput("chance", "", "frame count " + std::to_string(frames) + " out of range");
    if (frames < 2L * o.window)
        failInput("chance", "", std::to_string(frames) + " frames are fewer than two windows (" + std::to_string(2L * o.window) +
                                    "): no circular shift keeps every window away from its true time");
    const long lo = o.window, count = frames - 2L * o.window + 1;  // shifts lo .. frames - window
    std::vector<long> out;
    if (count <= o.shifts) {
        for (long i = 0; i < count; ++i) out.push_back(lo + i);
        return out;
    }
    // Floyd's sampling: `shifts` distinct values, each subset equally likely.
    Rng rng(o.seed, kChanceShiftTag);
    std::set<long> chosen;
    for (long j = count - o.shifts; j < count; ++j) {
        const long t = static_cast<long>(rng.uniformBelow(static_cast<uint64_t>(j + 1)));
        chosen.insert(chosen.count(t) ? j : t);
    }
    for (long v : chosen) out.push_back(lo + v);
    return out;
}

ChanceDistribution chanceDistribution(const Eigen::MatrixXd& truth, const FrameMask& mask, const MetricOptions& options,
                                      const Eigen::MatrixXd* other) {
    validateOptions(options);
    refuseTrainFit("chance", options);
    const Eigen::MatrixXd& source = other ? *other : truth;
    if (source.cols() != truth.cols())
        failInput("chance", "", "the other track has " + std::to_string(source.cols()) + " frames, the ground truth " +
                                    std::to_string(truth.cols()));
    checkMask("chance", mask, truth.cols());
    // The shifted track is used at every frame, so all of it must be finite.
    checkFinite("chance", "the shifted track", source, {});
    ChanceDistribution c;
    c.shifts = chanceShifts(truth.cols(), options);
    c.values = shiftedScores("chance", truth, source, true, c.shifts, mask, options);
    std::vector<double> finite;
    for (double v : c.values)
        if (std::isfinite(v)) finite.push_back(v);
    c.mean = finite.empty() ? kNaN : std::accumulate(finite.begin(), finite.end(), 0.0) / finite.size();
    c.p95 = quantile(finite, 0.95);
    return c;
}

double percentile(std::vector<double> values, double q) { return quantile(std::move(values), q); }

double pValue(const ChanceDistribution& chance, double score) {
    if (std::isnan(score)) return kNaN;
    long n = 0, above = 0;
    for (double v : chance.values) {
        if (std::isnan(v)) continue;
        ++n;
        above += v >= score;
    }
    return (1.0 + above) / (1.0 + n);
}

ChanceCorrected chanceCorrectedLocalCca(const Eigen::MatrixXd& feature, const Eigen::MatrixXd& motion, const FrameMask& mask,
                                        const MetricOptions& options) {
    validateOptions(options);
    const char* name = "chance-corrected local CCA";
    refuseTrainFit(name, options);
    ChanceCorrected r;
    const LocalCcaResult raw = runLocalCca(name, feature, motion, mask, options);
    r.raw = raw.scores.empty() ? kNaN : raw.mean;
    checkFinite(name, "motion", motion, {});
    r.shifts = chanceShifts(motion.cols(), options);
    r.shifted = shiftedScores(name, feature, motion, false, r.shifts, mask, options);
    double sum = 0;
    long n = 0;
    for (double v : r.shifted)
        if (std::isfinite(v)) sum += v, ++n;
    r.shiftedMean = n ? sum / n : kNaN;
    r.corrected = r.raw - r.shiftedMean;
    return r;
}

ChanceCorrected chanceCorrectedLocalCca(const Eigen::MatrixXf& feature, const Eigen::MatrixXd& motion, const FrameMask& mask,
                                        const MetricOptions& options) {
    return chanceCorrectedLocalCca(Eigen::MatrixXd(feature.cast<double>()), motion, mask, options);
}

double globalCca(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const FrameMask& mask, double reg) {
    long count = 0;
    for (Eigen::Index t = 0; t < y.cols(); ++t) count += used(mask, t);
    if (count < 8) return kNaN;
    Eigen::MatrixXd a(x.rows(), count), b(y.rows(), count);
    for (Eigen::Index t = 0, c = 0; t < y.cols(); ++t)
        if (used(mask, t)) a.col(c) = x.col(t), b.col(c++) = y.col(t);
    return cca(a, b, 1, reg).correlations(0);
}

PredictionScore scorePrediction(const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& truth, const FrameMask& mask,
                                const MetricOptions& options, const LocalCcaPair* pair) {
    PredictionScore r;
    r.nmse = nmse(prediction, truth, mask).mean;
    r.local = localCcaSummary(prediction, truth, mask, options, pair);
    r.localCca = r.local.mean;
    r.low = r.local.low;
    r.high = r.local.high;
    r.windows = int(r.local.windowScores.size());
    r.globalCca = globalCca(prediction, truth, mask, options.reg);
    return r;
}

}  // namespace headmotion
