// The one seed rule and the one generator. Every seeded thing (weights, batch order, dropout,
// bootstrap draws, the synthetic corpus, the MUSHRA design, blinks) draws from an Rng made from
// the seed it is given and a fixed tag of its own, Rng(seed, tag) = splitmix64 started at
// seedFor(seed, tag), so two parts never share a stream and a run is reproduced by its seed alone.
//
//   Rng rng(seed, kShuffleTag);
//   uint64_t i = rng.uniformBelow(n);   // unbiased, in [0, n)
//   double u = rng.uniform();           // [0, 1), 53 bits
//   double g = rng.normal();            // standard normal (Box-Muller)
//
// Every draw is specified here bit for bit (the std:: distributions are implementation-defined),
// so a seed gives the same numbers with any compiler and standard library.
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

// splitmix64 (Steele, Lea and Flood 2014): 64 bits of state, passes BigCrush, and cheap to
// start, so every part of a run can have a stream of its own.
class Rng {
public:
    Rng(uint64_t seed, uint64_t tag) : state_(seedFor(seed, tag)) {}

    uint64_t next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    // Unbiased integer in [0, n) by Lemire's multiply-and-reject; 0 when n is 0.
    uint64_t uniformBelow(uint64_t n) {
        if (n == 0) return 0;
        unsigned __int128 m = (unsigned __int128)next() * n;
        uint64_t low = uint64_t(m);
        if (low < n) {
            const uint64_t threshold = (0 - n) % n;
            while (low < threshold) {
                m = (unsigned __int128)next() * n;
                low = uint64_t(m);
            }
        }
        return uint64_t(m >> 64);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    double normal() {  // Box-Muller, one value per call; 1 - u keeps the logarithm finite
        const double u1 = 1.0 - uniform(), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }

private:
    uint64_t state_;
};

}  // namespace headmotion
