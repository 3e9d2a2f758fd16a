#include "blinks.h"

#include <algorithm>
#include <cmath>

#include "headmotion/seed.h"

namespace headmotion::render {
namespace {

constexpr uint64_t kBlinkTag = 0xB11AC;  // the schedule's stream under the one seed rule

// Gamma(3, mean / 3) as the sum of three exponentials, from seed.h's generator (so a seed means
// the same blinks with any standard library; std::gamma_distribution is not specified bit for bit).
// 1 - u is in (0, 1], so the logarithm is finite.
double gamma3(Rng& rng, double mean) {
    return -mean / 3.0 * std::log((1.0 - rng.uniform()) * (1.0 - rng.uniform()) * (1.0 - rng.uniform()));
}

double ease(double x) { return x * x * (3.0 - 2.0 * x); }

}  // namespace

BlinkSchedule::BlinkSchedule(const BlinkOptions& o, double endSeconds) {
    if (!o.enabled || !(o.perMinute > 0.0) || !(endSeconds > 0.0)) return;
    Rng random(o.seed, kBlinkTag);
    const double meanDuration = 0.5 * (o.minSeconds + o.maxSeconds);
    // The gap after the floor has the mean that makes the rate perMinute.
    const double meanGap = std::max(60.0 / o.perMinute - meanDuration - o.minGapSeconds, 0.05);
    double t = random.uniform() * 60.0 / o.perMinute;  // the first blink is not at 0
    while (t < endSeconds) {
        const double seconds = o.minSeconds + (o.maxSeconds - o.minSeconds) * random.uniform();
        blinks_.push_back({t, seconds});
        t += seconds + o.minGapSeconds + gamma3(random, meanGap);
    }
}

float BlinkSchedule::closure(double t) const {
    auto after = std::upper_bound(blinks_.begin(), blinks_.end(), t, [](double x, const Blink& b) { return x < b.start; });
    if (after == blinks_.begin()) return 0.0f;
    const Blink& b = *std::prev(after);
    const double x = (t - b.start) / b.seconds;
    if (x >= 1.0) return 0.0f;
    return float(x < 0.4 ? ease(x / 0.4) : ease((1.0 - x) / 0.6));
}

}  // namespace headmotion::render
