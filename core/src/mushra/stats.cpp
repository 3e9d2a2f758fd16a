// MUSHRA statistics: summaries with intervals, Wilcoxon signed-rank (scipy 1.10's defaults),
// Holm's correction. Definitions in mushra.h.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "headmotion/mushra.h"

namespace headmotion::mushra {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Continued fraction of the regularised incomplete beta (modified Lentz).
double betaContinuedFraction(double a, double b, double x) {
    const double tiny = 1e-300;
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    if (std::abs(d) < tiny) d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 10000; ++m) {
        const double m2 = 2.0 * m;
        double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        d = 1.0 + aa * d;
        if (std::abs(d) < tiny) d = tiny;
        c = 1.0 + aa / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1.0 / d;
        h *= d * c;
        aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        d = 1.0 + aa * d;
        if (std::abs(d) < tiny) d = tiny;
        c = 1.0 + aa / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (std::abs(del - 1.0) < 1e-16) break;
    }
    return h;
}

double regularisedBeta(double a, double b, double x) {
    if (x <= 0) return 0;
    if (x >= 1) return 1;
    const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
    if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
    return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

double studentTCdf(double t, double df) {
    const double tail = 0.5 * regularisedBeta(df / 2.0, 0.5, df / (df + t * t));
    return t >= 0 ? 1.0 - tail : tail;
}

// Average ranks (1-based) of |values|, as scipy.stats.rankdata's "average".
std::vector<double> averageRanks(const std::vector<double>& v, std::vector<long>* tieSizes) {
    std::vector<std::size_t> order(v.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    std::vector<double> rank(v.size());
    for (std::size_t i = 0; i < order.size();) {
        std::size_t j = i;
        while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
        const double r = 0.5 * double(i + j) + 1.0;
        for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
        if (tieSizes && j > i) tieSizes->push_back(long(j - i + 1));
        i = j + 1;
    }
    return rank;
}

double quantileSorted(const std::vector<double>& s, double q) {
    const double pos = q * double(s.size() - 1);
    const std::size_t lo = std::size_t(std::floor(pos));
    const std::size_t hi = std::min(s.size() - 1, lo + 1);
    return s[lo] + (pos - double(lo)) * (s[hi] - s[lo]);
}

}  // namespace

double normalSf(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

double studentTQuantile(double p, double df) {
    if (!(p > 0 && p < 1) || !(df > 0)) return kNaN;
    if (p < 0.5) return -studentTQuantile(1.0 - p, df);
    double lo = 0, hi = 1;
    while (studentTCdf(hi, df) < p && hi < 1e12) hi *= 2;
    for (int i = 0; i < 200 && hi - lo > 1e-14 * std::max(1.0, hi); ++i) {
        const double mid = 0.5 * (lo + hi);
        (studentTCdf(mid, df) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

WilcoxonResult wilcoxonSignedRank(const std::vector<double>& differences) {
    WilcoxonResult r;
    std::vector<double> d = differences;
    const long nAll = long(d.size());
    if (nAll == 0) return r;
    const long zeros = long(std::count(d.begin(), d.end(), 0.0));
    r.exact = nAll <= 50 && zeros == 0;
    if (!r.exact) d.erase(std::remove(d.begin(), d.end(), 0.0), d.end());
    const long n = long(d.size());
    r.n = n;
    if (n == 0) {  // every pair equal: no evidence of a difference (scipy raises)
        r.p = 1.0;
        return r;
    }
    std::vector<double> absd(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) absd[i] = std::abs(d[i]);
    std::vector<long> ties;
    const std::vector<double> rank = averageRanks(absd, &ties);
    double rPlus = 0, rMinus = 0;
    for (std::size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? rPlus : rMinus) += d[i] != 0 ? rank[i] : 0.0;
    r.statistic = std::min(rPlus, rMinus);
    if (r.exact) {
        // Null distribution of R+ over ranks 1..n, built as scipy's _get_wilcoxon_distr.
        std::vector<double> pmf(1, 1.0);
        for (long k = 1; k <= n; ++k) {
            std::vector<double> next(std::size_t(k * (k + 1) / 2 + 1), 0.0);
            const std::size_t m = pmf.size();
            for (std::size_t i = 0; i < m; ++i) next[i] += pmf[i] * 0.5;
            for (std::size_t i = 0; i < m; ++i) next[next.size() - m + i] += pmf[i] * 0.5;
            pmf.swap(next);
        }
        const long rp = long(rPlus);  // scipy truncates tied (half-integer) rank sums
        if (rp == long(pmf.size() - 1) / 2) {
            r.p = 1.0;
        } else {
            double less = 0, greater = 0;
            for (long i = 0; i <= rp; ++i) less += pmf[std::size_t(i)];
            for (long i = rp; i < long(pmf.size()); ++i) greater += pmf[std::size_t(i)];
            r.p = std::clamp(2.0 * std::min(less, greater), 0.0, 1.0);
        }
    } else {
        const double nn = double(n);
        const double mean = nn * (nn + 1.0) * 0.25;
        double var = nn * (nn + 1.0) * (2.0 * nn + 1.0);
        for (long t : ties) var -= 0.5 * double(t) * (double(t) * double(t) - 1.0);
        const double se = std::sqrt(var / 24.0);
        const double z = se > 0 ? (r.statistic - mean) / se : 0.0;
        r.p = 2.0 * normalSf(std::abs(z));
    }
    return r;
}

std::vector<double> holm(const std::vector<double>& p) {
    const std::size_t m = p.size();
    std::vector<std::size_t> order(m);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
    std::vector<double> adjusted(m);
    double running = 0;
    for (std::size_t j = 0; j < m; ++j) {
        running = std::max(running, std::min(1.0, double(m - j) * p[order[j]]));
        adjusted[order[j]] = running;
    }
    return adjusted;
}

ConditionSummary summarise(const std::string& condition, std::vector<double> x) {
    ConditionSummary s;
    s.condition = condition;
    s.n = long(x.size());
    if (x.empty()) {
        s.median = s.mean = s.sd = kNaN;
        s.medianCi = s.meanCi = {kNaN, kNaN};
        return s;
    }
    std::sort(x.begin(), x.end());
    const std::size_t n = x.size();
    s.median = quantileSorted(x, 0.5);
    s.mean = std::accumulate(x.begin(), x.end(), 0.0) / double(n);
    double ss = 0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.sd = n > 1 ? std::sqrt(ss / double(n - 1)) : kNaN;
    if (n > 1) {
        const double h = studentTQuantile(0.975, double(n - 1)) * s.sd / std::sqrt(double(n));
        s.meanCi = {s.mean - h, s.mean + h};
    } else {
        s.meanCi = {kNaN, kNaN};
    }
    // Largest k with P(Bin(n, 1/2) <= k - 1) <= 0.025.
    long k = 0;
    double cdf = 0;
    for (long j = 0; j < long(n); ++j) {
        const double logPmf = std::lgamma(double(n) + 1) - std::lgamma(double(j) + 1) - std::lgamma(double(n - j) + 1) - double(n) * std::log(2.0);
        cdf += std::exp(logPmf);  // cdf = P(X <= j)
        if (cdf <= 0.025 + 1e-12) k = j + 1;
        else break;
    }
    if (k < 1) s.medianCi = {x.front(), x.back()};
    else s.medianCi = {x[std::size_t(k - 1)], x[n - std::size_t(k)]};
    return s;
}

}  // namespace headmotion::mushra
