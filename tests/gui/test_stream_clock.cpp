// The audio clock's arithmetic (app/gui/stream_clock.h) fed a simulated device: buffers of 10 ms
// called back on time, each frame heard 30 ms after its callback. Whatever the device reports as
// DAC time (right, missing, constant, going backwards, far ahead, in another time base), the clock
// must move with the frames the device plays; a seek holds until the device plays the new frame,
// and never longer than maxHold() when the device goes quiet. No timing: `now` is given.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "stream_clock.h"

using namespace headmotion::gui;

namespace {

constexpr double kRate = 48000, kLatency = 0.03, kBuffer = 480;  // 10 ms buffers
constexpr double kStreamBase = 1000;  // the device's clock reads 1000 s when ours reads 0

// DAC time the device reports for a buffer whose callback ran at `at` (our clock) as buffer k.
using DacFn = std::function<double(double at, int k)>;

// A device playing from take frame `from` after seek `seek` made at time 0: callback k at
// k * 10 ms + 1 ms, its first frame heard kLatency later. Reports buffers [first, last).
void play(StreamClock& clock, std::uint64_t seek, long from, int first, int last, const DacFn& dac) {
    for (int k = first; k < last; ++k) {
        BufferReport r;
        r.handed = (long long)(k * kBuffer);
        r.frame = from + long(k * kBuffer);
        r.at = 0.001 + k * kBuffer / kRate;
        r.streamTime = kStreamBase + r.at;
        r.dacTime = dac(r.at, k);
        r.seek = seek;
        r.seekHanded = 0;
        r.seekFrame = from;
        clock.report(r);
    }
}

// The take frame the simulated device plays at `now` when it plays each frame `delay` after its callback.
double truth(long from, double now, double delay = kLatency) { return from + std::max(0.0, now - 0.001 - delay) * kRate; }

// Two seconds of playback; the clock's frame just before each callback must rise and stay
// within `tolerance` seconds of what the device plays (each frame `delay` after its callback).
void expectFollowsThePlayedFrames(const DacFn& dac, double delay, double tolerance, bool trusted) {
    StreamClock clock(kRate, kLatency);
    const std::uint64_t seek = clock.seek(48000, 0.0);
    double last = -1;
    for (int k = 0; k < 200; ++k) {
        play(clock, seek, 48000, k, k + 1, dac);
        const double now = 0.001 + (k + 1) * kBuffer / kRate - 1e-4;
        const double f = clock.frameAt(now);
        if (now > 0.1) {
            EXPECT_NEAR(f, truth(48000, now, delay), tolerance * kRate) << "buffer " << k;
            EXPECT_GT(f, last) << "buffer " << k << ": the clock did not move";
        }
        last = f;
    }
    EXPECT_EQ(clock.dacTrusted(), trusted);
    EXPECT_NEAR(clock.frameAt(2.0), truth(48000, 2.0, delay), tolerance * kRate);
}

}  // namespace

TEST(StreamClock, FollowsAWellBehavedDevicesDacTime) {
    // The DAC time says 25 ms, the stream's latency 30: the clock believes the DAC time.
    expectFollowsThePlayedFrames([](double at, int) { return kStreamBase + at + 0.025; }, 0.025, 1e-9, true);
}

TEST(StreamClock, MovesWithThePlayedFramesWhateverTheDacTimeSays) {
    // The device plays each frame the stream's latency after its callback, so the fallback is exact.
    const std::pair<const char*, DacFn> devices[] = {
        {"zero", [](double, int) { return 0.0; }},
        {"constant", [](double, int) { return kStreamBase + 0.2; }},
        {"each value twice", [](double at, int k) { return kStreamBase + at - (k % 2) * kBuffer / kRate + kLatency; }},
        {"stepping back every other buffer", [](double at, int k) { return kStreamBase + at + (k % 2 ? 0.0 : 0.025); }},
        {"going backwards", [](double at, int) { return kStreamBase + 10 - at; }},
        {"far in the future", [](double at, int) { return kStreamBase + at + 100; }},
        {"another time base (ours, not the stream's)", [](double at, int) { return at + kLatency; }},
        {"not a number", [](double, int) { return std::nan(""); }},
    };
    for (const auto& [name, dac] : devices) {
        SCOPED_TRACE(name);
        expectFollowsThePlayedFrames(dac, kLatency, 1e-9, false);
    }
}

TEST(StreamClock, AnOccasionalBadDacTimeIsOutvoted) {
    // The device plays 25 ms after the callback and says so, but every 10th report is 0 and the
    // one two later far off: for those the fallback (30 ms) takes over, then the DAC time again.
    expectFollowsThePlayedFrames(
        [](double at, int k) { return k % 10 == 3 ? 0.0 : k % 10 == 5 ? kStreamBase + at + 50 : kStreamBase + at + 0.025; }, 0.025,
        0.0051, true);
}

TEST(StreamClock, LateCallbacksUnderLoadDoNotShakeTheClock) {
    // As through ALSA's jack plugin: the DAC time is the callback's moment + the buffer, so a
    // callback that runs 4 or 8 ms late says its buffer is heard 4 or 8 ms late; the device plays
    // on in step. The clock stays on what is played (the earliest report of the last half second).
    StreamClock clock(kRate, kLatency);
    const std::uint64_t seek = clock.seek(0, 0.0);
    for (int k = 0; k < 200; ++k) {
        BufferReport r;
        r.handed = (long long)(k * kBuffer), r.frame = long(k * kBuffer), r.seek = seek;
        r.at = 0.001 + k * kBuffer / kRate + 0.004 * ((k * 7) % 3);
        r.streamTime = kStreamBase + r.at;
        r.dacTime = r.streamTime + kLatency;
        clock.report(r);
        const double now = 0.001 + (k + 1) * kBuffer / kRate - 1e-4;  // after this callback, before the next
        if (k >= 3) {
            EXPECT_NEAR(clock.frameAt(now), truth(0, now), 1e-6) << "buffer " << k;
        }
    }
    EXPECT_TRUE(clock.dacTrusted());
}

TEST(StreamClock, HoldsAtASeekUntilTheDevicePlaysIt) {
    StreamClock clock(kRate, kLatency);
    std::uint64_t seek = clock.seek(0, 0.0);
    play(clock, seek, 0, 0, 50, [](double at, int) { return kStreamBase + at + kLatency; });
    // A seek to 5 s at 0.5 s; the device still reports a buffer it filled before it.
    seek = clock.seek(5 * 48000, 0.5);
    BufferReport old;
    old.handed = 50 * 480, old.frame = 50 * 480, old.at = 0.501, old.streamTime = kStreamBase + 0.501, old.dacTime = old.streamTime + kLatency;
    old.seek = seek - 1;
    clock.report(old);
    EXPECT_EQ(clock.frameAt(0.52), 5 * 48000);
    // The first buffer after the seek: handed at 0.511, heard at 0.541.
    BufferReport r;
    r.handed = 51 * 480, r.frame = 5 * 48000, r.at = 0.511, r.streamTime = kStreamBase + 0.511, r.dacTime = r.streamTime + kLatency;
    r.seek = seek, r.seekHanded = r.handed, r.seekFrame = r.frame;
    clock.report(r);
    EXPECT_EQ(clock.frameAt(0.53), 5 * 48000);  // what was handed before the seek is still playing
    EXPECT_EQ(clock.frameAt(0.5405), 5 * 48000);
    EXPECT_NEAR(clock.frameAt(0.551), 5 * 48000 + 0.010 * kRate, 1e-6);
}

TEST(StreamClock, NeverHoldsLongerThanTheLatencyAndAMarginWhenTheDeviceGoesQuiet) {
    StreamClock clock(kRate, kLatency);
    clock.seek(48000, 1.0);  // no buffer ever comes after it
    EXPECT_EQ(clock.frameAt(1.0 + clock.maxHold() - 0.001), 48000);
    EXPECT_NEAR(clock.maxHold(), kLatency + StreamClock::kHoldMargin, 1e-12);
    EXPECT_NEAR(clock.frameAt(1.0 + clock.maxHold() + 2.0), 48000 + 2.0 * kRate, 1e-6);
    // A device that stops calling back mid-play: the clock runs on from its last buffer.
    StreamClock stalled(kRate, kLatency);
    const std::uint64_t seek = stalled.seek(0, 0.0);
    play(stalled, seek, 0, 0, 10, [](double, int) { return 0.0; });
    EXPECT_NEAR(stalled.frameAt(3.0), truth(0, 3.0), 1e-6);
}

TEST(StreamClock, ALateFirstBufferNeverMovesTheClockBackAndThenItFollowsTheSound) {
    StreamClock clock(kRate, kLatency);
    const std::uint64_t seek = clock.seek(0, 0.0);
    const double hold = clock.maxHold();
    const double before = clock.frameAt(0.4);  // the hold ran out: moving on our clock
    EXPECT_NEAR(before, (0.4 - hold) * kRate, 1e-6);
    // The device's first buffer comes at 0.4 s and is heard at 0.43 s.
    BufferReport r;
    r.handed = 0, r.frame = 0, r.at = 0.4, r.streamTime = kStreamBase + 0.4, r.dacTime = 0, r.seek = seek;
    clock.report(r);
    double last = before;
    for (double now = 0.4; now < 1.5; now += 0.005) {
        const double f = clock.frameAt(now);
        EXPECT_GE(f, last) << now;
        last = f;
    }
    // Caught up: what the device plays (heard from 0.43 s).
    EXPECT_NEAR(clock.frameAt(1.5), (1.5 - 0.43) * kRate, 1e-6);
}

TEST(StreamClock, ALoopWrapInsideABufferMapsToTheLoopStart) {
    // The loop is [1 s, 2 s) = frames [48000, 96000); a seek to 95520. The first buffer plays
    // 95520..95999, the callback wraps, the second starts at 48000, the third at 48480.
    StreamClock clock(kRate, 0.0);
    const std::uint64_t seek = clock.seek(95520, 0.0);
    const long frames[] = {95520, 48000, 48480};
    for (int k = 0; k < 3; ++k) {
        BufferReport r;
        r.handed = 480 * k, r.frame = frames[k], r.at = 0.01 * k, r.streamTime = kStreamBase + r.at, r.dacTime = r.streamTime;
        r.seek = seek, r.seekHanded = 0, r.seekFrame = 95520;
        clock.report(r);
    }
    EXPECT_NEAR(clock.frameAt(0.005), 95520 + 240, 1e-6);  // inside the first buffer
    EXPECT_NEAR(clock.frameAt(0.015), 48000 + 240, 1e-6);  // after the wrap
    EXPECT_NEAR(clock.frameAt(0.025), 48480 + 240, 1e-6);
}
