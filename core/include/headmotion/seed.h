// The one seed rule: every seeded thing (weights, batch order, dropout, bootstrap draws) takes
// seedFor(base, tag) of the run's seed and a fixed tag of its own, so two parts never share a
// stream and a run is reproduced by its seed alone.
#pragma once
#include <cmath>
#include <cstdint>

namespace headmotion {

// splitmix64's finaliser over (base, tag): well mixed for neighbouring tags and seeds.
inline uint64_t seedFor(uint64_t base, uint64_t tag) {
    uint64_t z = base * 0x9E3779B97F4A7C15ull + tag * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// alpha in thousandths, the resolution at which two alphas count as the same (the sweep's
// folder names, the cache keys, the seeds of an alpha's training).
inline long alphaKey(double alpha) { return long(std::llround(alpha * 1000.0)); }

// The seed of something trained for one alpha: a function of (base, tag, alpha) alone, so the
// result at an alpha does not depend on which alphas were trained before it.
inline uint64_t seedFor(uint64_t base, uint64_t tag, double alpha) {
    return seedFor(seedFor(base, tag), uint64_t(alphaKey(alpha)) + 0x51ED270B27A1ull);
}

}  // namespace headmotion
