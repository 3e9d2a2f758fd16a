// When the eyes blink: a seeded schedule on the take's own time axis, so every head drawn at
// the same moment of a take (the cells of a grid, the conditions of a MUSHRA segment, the
// window's heads) closes its eyes at the same frames and no system is favoured by its blinks.
//
//   BlinkSchedule blinks(BlinkOptions{}, take.duration());   // the whole take, from 0
//   pose.blink = blinks.closure(t);                          // 0 open .. 1 closed
//
// Rates from the literature on conversational blinking: 15-20 a minute, 100-150 ms each, the
// lids closing faster than they open; intervals are gamma-distributed (shape 3) with a floor,
// which gives the bursts and pauses of real blinking rather than a metronome.
#pragma once
#include <cstdint>
#include <vector>

namespace headmotion::render {

struct BlinkOptions {
    bool enabled = true;          // false: closure() is always 0 (--blink off)
    uint64_t seed = 20201025;     // any seed gives the same statistics; this one is the default
    double perMinute = 17.0;      // mean rate
    double minSeconds = 0.10, maxSeconds = 0.15;  // duration of one blink, uniform between
    double minGapSeconds = 0.8;   // no blink starts sooner than this after the last ended
};

struct Blink {
    double start = 0, seconds = 0;
};

class BlinkSchedule {
public:
    BlinkSchedule() = default;    // no blinks
    // Every blink from time 0 to `endSeconds`: the same options give the same blinks, and a
    // longer end only appends to them.
    BlinkSchedule(const BlinkOptions& options, double endSeconds);

    // How closed the lids are at time t (seconds): 0 outside a blink; inside, closing in the
    // first 40 % and opening in the rest, each with a smooth ease.
    float closure(double t) const;
    const std::vector<Blink>& blinks() const { return blinks_; }

private:
    std::vector<Blink> blinks_;   // in time order, not overlapping
};

}  // namespace headmotion::render
