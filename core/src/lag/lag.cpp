#include "headmotion/lag.h"

#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "headmotion/features.h"
#include "headmotion/table.h"
#include "headmotion/seed.h"

namespace headmotion {
namespace {

constexpr uint64_t kShiftTag = 0x1A65;  // the chance shifts' stream
constexpr long kMinPairs = 50;
const char* const kAxes[3] = {"rx", "ry", "rz"};

// The feature's columns whitened over its used frames (so the multiple correlation is the norm
// of the correlations with the columns), a 1-d feature standardised.
Eigen::MatrixXd whitened(const LagFeature& f) {
    const Eigen::Index n = f.values.cols();
    long count = 0;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(f.values.rows());
    for (Eigen::Index t = 0; t < n; ++t)
        if (f.use[std::size_t(t)]) mean += f.values.col(t), ++count;
    if (count < 2) return Eigen::MatrixXd::Zero(f.values.rows(), n);
    mean /= double(count);
    const Eigen::MatrixXd centred = f.values.colwise() - mean;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(f.values.rows(), f.values.rows());
    for (Eigen::Index t = 0; t < n; ++t)
        if (f.use[std::size_t(t)]) cov.noalias() += centred.col(t) * centred.col(t).transpose();
    cov /= double(count);
    cov.diagonal().array() += 1e-9 * (cov.trace() / double(cov.rows()) + 1e-12);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
    const Eigen::MatrixXd w = eig.eigenvectors() * eig.eigenvalues().cwiseMax(1e-12).cwiseSqrt().cwiseInverse().asDiagonal() *
                              eig.eigenvectors().transpose();
    return w * centred;
}

// Correlation of the whitened feature z at t with y at t + lag, over the frames both use:
// Pearson's r for one row, the multiple correlation for several.
double correlationAt(const Eigen::MatrixXd& z, const std::vector<uint8_t>& use, const Eigen::VectorXd& y,
                     const std::vector<uint8_t>& valid, int lag, bool signedR) {
    const Eigen::Index n = z.cols();
    const Eigen::Index d = z.rows();
    Eigen::VectorXd sz = Eigen::VectorXd::Zero(d), szy = Eigen::VectorXd::Zero(d), szz = Eigen::VectorXd::Zero(d);
    double sy = 0, syy = 0;
    long count = 0;
    for (Eigen::Index t = std::max<Eigen::Index>(0, -lag); t < n && t + lag < y.size(); ++t) {
        if (!use[std::size_t(t)] || !valid[std::size_t(t + lag)]) continue;
        const double v = y[t + lag];
        sz += z.col(t);
        szz += z.col(t).cwiseProduct(z.col(t));
        szy += z.col(t) * v;
        sy += v;
        syy += v * v;
        ++count;
    }
    if (count < kMinPairs) return std::numeric_limits<double>::quiet_NaN();
    const double c = double(count);
    const double vy = syy / c - (sy / c) * (sy / c);
    if (!(vy > 0)) return std::numeric_limits<double>::quiet_NaN();
    const Eigen::VectorXd cov = szy / c - (sz / c) * (sy / c);
    const Eigen::VectorXd vz = (szz / c - (sz / c).cwiseProduct(sz / c)).cwiseMax(1e-300);
    const Eigen::VectorXd r = cov.cwiseQuotient((vz * vy).cwiseSqrt());
    if (signedR && d == 1) return r[0];
    return std::min(1.0, r.norm());
}

// Frame-to-frame changes, a frame used only when it and the one before are.
template <class M>
void differenced(M& values, std::vector<uint8_t>& use) {
    for (Eigen::Index t = values.cols() - 1; t > 0; --t) {
        values.col(t) -= values.col(t - 1);
        use[std::size_t(t)] = use[std::size_t(t)] && use[std::size_t(t - 1)];
    }
    if (!use.empty()) use[0] = 0;
}

double percentile(std::vector<double> v, double p) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double at = p * double(v.size() - 1);
    const std::size_t lo = std::size_t(std::floor(at));
    const std::size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (at - double(lo)) * (v[hi] - v[lo]);
}

}  // namespace

LagInput lagInput(const Signal& mono4k, const Eigen::Matrix3Xd& motion, const std::vector<uint8_t>& valid,
                  const std::vector<uint8_t>& speaking, const std::vector<std::string>& names) {
    LagInput in;
    const Eigen::MatrixXf frames = waveformFrames(mono4k);
    const Eigen::Index n = std::min<Eigen::Index>({frames.cols(), motion.cols(), Eigen::Index(speaking.size()), Eigen::Index(valid.size())});
    in.motion = motion.leftCols(n);
    in.valid.assign(valid.begin(), valid.begin() + n);
    const std::vector<uint8_t> speech(speaking.begin(), speaking.begin() + n);
    for (const std::string& name : names) {
        LagFeature f;
        f.name = name;
        f.use = speech;
        if (name == "energy") {
            f.values.resize(1, n);
            for (Eigen::Index t = 0; t < n; ++t) f.values(0, t) = std::log(1e-6 + double(frames.col(t).cast<double>().squaredNorm()) / kFrameLength);
        } else if (name == "f0") {
            const F0Track track = trackF0(mono4k);
            f.values = Eigen::MatrixXd::Zero(1, n);
            for (Eigen::Index t = 0; t < n; ++t) {
                const float hz = std::size_t(t) < track.f0.size() ? track.f0[std::size_t(t)] : 0.0f;
                if (hz > 0) f.values(0, t) = std::log(double(hz));
                else f.use[std::size_t(t)] = 0;  // lf0 on voiced frames only
            }
        } else if (name == "mfcc") {
            f.values = mfcc39(mono4k).cast<double>().leftCols(n);
        } else {
            throw std::invalid_argument("unknown lag feature '" + name + "' (energy, f0 or mfcc)");
        }
        in.features.push_back(std::move(f));
    }
    return in;
}

std::vector<LagCurve> lagAnalysis(const LagInput& in, const LagOptions& o) {
    const Eigen::Index n = in.motion.cols();
    const int maxLag = int(std::lround(o.maxLagSeconds * kFrameRate));
    const long minShift = std::lround(o.minShiftSeconds * kFrameRate);
    // The same shifts for every curve, so their chance bands compare.
    std::vector<long> shifts;
    Rng rng(o.seed, kShiftTag);
    if (n > 2 * minShift)
        for (int s = 0; s < o.shifts; ++s) shifts.push_back(minShift + long(rng.uniformBelow(uint64_t(n - 2 * minShift))));
    std::vector<LagCurve> curves;
    Eigen::Matrix3Xd motion = in.motion;
    std::vector<uint8_t> motionValid = in.valid;
    if (o.prewhiten) differenced(motion, motionValid);
    for (const LagFeature& given : in.features) {
        LagFeature f = given;
        if (o.prewhiten) differenced(f.values, f.use);
        const Eigen::MatrixXd z = whitened(f);
        const bool signedR = f.values.rows() == 1;
        for (int a = 0; a < 3; ++a) {
            LagCurve c;
            c.feature = f.name;
            c.axis = kAxes[a];
            const Eigen::VectorXd y = motion.row(a).transpose();
            for (int lag = -maxLag; lag <= maxLag; ++lag) {
                c.lagFrames.push_back(lag);
                c.r.push_back(correlationAt(z, f.use, y, motionValid, lag, signedR));
            }
            std::vector<double> chance, chancePeaks;
            for (long s : shifts) {
                Eigen::VectorXd shifted(n);
                std::vector<uint8_t> valid(static_cast<std::size_t>(n));
                for (Eigen::Index t = 0; t < n; ++t) {
                    shifted[t] = y[(t + s) % n];
                    valid[std::size_t(t)] = motionValid[std::size_t((t + s) % n)];
                }
                double peak = 0;
                for (int lag = -maxLag; lag <= maxLag; lag += 5) {
                    const double r = correlationAt(z, f.use, shifted, valid, lag, signedR);
                    chance.push_back(r);
                    if (std::isfinite(r)) peak = std::max(peak, std::abs(r));
                }
                chancePeaks.push_back(peak);
            }
            c.chanceLow = percentile(chance, 0.025);
            c.chanceHigh = percentile(chance, 0.975);
            c.chancePeak = percentile(chancePeaks, 0.95);
            double best = -1;
            for (std::size_t i = 0; i < c.r.size(); ++i) {
                const double v = signedR ? std::abs(c.r[i]) : c.r[i];
                if (std::isfinite(v) && v > best) best = v, c.peak = int(i);
            }
            curves.push_back(std::move(c));
        }
    }
    return curves;
}

void appendLagInput(LagInput& all, const LagInput& part, int gapFrames) {
    if (all.features.empty()) {
        all = part;
        return;
    }
    const Eigen::Index gap = all.motion.cols() > 0 ? gapFrames : 0;
    const Eigen::Index n0 = all.motion.cols(), n = n0 + gap + part.motion.cols();
    all.motion.conservativeResize(3, n);
    all.motion.middleCols(n0, gap).setZero();
    all.motion.rightCols(part.motion.cols()) = part.motion;
    all.valid.resize(std::size_t(n0 + gap), 0);
    all.valid.insert(all.valid.end(), part.valid.begin(), part.valid.end());
    for (std::size_t i = 0; i < all.features.size() && i < part.features.size(); ++i) {
        LagFeature& f = all.features[i];
        f.values.conservativeResize(f.values.rows(), n);
        f.values.middleCols(n0, gap).setZero();
        f.values.rightCols(part.motion.cols()) = part.features[i].values;
        f.use.resize(std::size_t(n0 + gap), 0);
        f.use.insert(f.use.end(), part.features[i].use.begin(), part.features[i].use.end());
    }
}

void writeLagCsv(const std::string& path, const std::vector<LagCurve>& curves) {
    writeFileAtomically(path, [&](std::ostream& o) {
        o << "feature,axis,lag_ms,r,chance_low,chance_high\n" << std::setprecision(6);
        for (const LagCurve& c : curves)
            for (std::size_t k = 0; k < c.r.size(); ++k)
                o << c.feature << ',' << c.axis << ',' << 10 * c.lagFrames[k] << ',' << c.r[k] << ',' << c.chanceLow << ',' << c.chanceHigh << '\n';
    });
}

std::string describe(const LagCurve& c) {
    char line[200];
    std::snprintf(line, sizeof line, "%-6s %s: peak r = %+.3f at %+5.0f ms (chance 95%%: %+.3f .. %+.3f; chance peak %.3f: %s)",
                  c.feature.c_str(), c.axis.c_str(), c.peakR(), c.peakLagMs(), c.chanceLow, c.chanceHigh, c.chancePeak,
                  c.peakClearsChance() ? "clears it" : "within chance");
    return line;
}

}  // namespace headmotion
