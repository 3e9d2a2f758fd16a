#include "blinks.h"

#include <algorithm>
#include <cmath>

#include "headmotion/seed.h"

namespace headmotion::render {
namespace {

constexpr uint64_t kBlinkTag = 0xB11AC;  // the schedule's stream under the one seed rule

// splitmix64 steps: a generator fully specified here, so a seed means the same blinks with
// any standard library (std::gamma_distribution is not).
struct Random {
    uint64_t state;
    double uniform() {  // (0, 1)
        state += 0x9E3779B97F4A7C15ull;
        uint64_t z = state;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return (double(z >> 11) + 0.5) / 9007199254740992.0;
    }
    double gamma3(double mean) { return -mean / 3.0 * std::log(uniform() * uniform() * uniform()); }
};

double ease(double x) { return x * x * (3.0 - 2.0 * x); }

}  // namespace

BlinkSchedule::BlinkSchedule(const BlinkOptions& o, double endSeconds) {
    if (!o.enabled || !(o.perMinute > 0.0) || !(endSeconds > 0.0)) return;
    Random random{seedFor(o.seed, kBlinkTag)};
    const double meanDuration = 0.5 * (o.minSeconds + o.maxSeconds);
    // The gap after the floor has the mean that makes the rate perMinute.
    const double meanGap = std::max(60.0 / o.perMinute - meanDuration - o.minGapSeconds, 0.05);
    double t = random.uniform() * 60.0 / o.perMinute;  // the first blink is not at 0
    while (t < endSeconds) {
        const double seconds = o.minSeconds + (o.maxSeconds - o.minSeconds) * random.uniform();
        blinks_.push_back({t, seconds});
        t += seconds + o.minGapSeconds + random.gamma3(meanGap);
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
