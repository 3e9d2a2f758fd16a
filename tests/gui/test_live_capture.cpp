// The live mode's parts without a device: the capture ring (order, split blocks and their times,
// a full ring dropping and counting, a producer and a consumer thread at once) and the jaw's
// running loud level against the offline one.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "capture_ring.h"
#include "compose.h"
#include "live_session.h"

using namespace headmotion;
using namespace headmotion::gui;

TEST(CaptureRing, KeepsOrderSplitsLongPushesAndTimesTheirBlocks) {
    CaptureRing ring(8, 1000.0);
    std::vector<float> a(10), b(CaptureBlock::kBlockSamples + 5);
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = float(i);
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = float(100 + i);
    ASSERT_TRUE(ring.push(a.data(), a.size(), 5.0));
    ASSERT_TRUE(ring.push(b.data(), b.size(), 6.0));
    const CaptureBlock* x = ring.front();
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->first, 0);
    EXPECT_EQ(x->count, 10u);
    EXPECT_EQ(x->captureTime, 5.0);
    EXPECT_EQ(x->samples[9], 9.0f);
    ring.pop();
    x = ring.front();
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->first, 10);
    EXPECT_EQ(x->count, CaptureBlock::kBlockSamples);
    EXPECT_EQ(x->samples[0], 100.0f);
    ring.pop();
    x = ring.front();
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->first, 10 + long(CaptureBlock::kBlockSamples));
    EXPECT_EQ(x->count, 5u);
    EXPECT_DOUBLE_EQ(x->captureTime, 6.0 + double(CaptureBlock::kBlockSamples) / 1000.0);  // moved on by the rate
    EXPECT_EQ(x->samples[4], float(100 + CaptureBlock::kBlockSamples + 4));
    ring.pop();
    EXPECT_EQ(ring.front(), nullptr);
    EXPECT_EQ(ring.overruns(), 0);
}

TEST(CaptureRing, FullRingDropsThePushCountsItAndLeavesAGapInTheIndex) {
    CaptureRing ring(3, 100.0);
    const std::vector<float> s(4, 1.0f);
    EXPECT_TRUE(ring.push(s.data(), s.size(), 0));
    EXPECT_TRUE(ring.push(s.data(), s.size(), 0));
    EXPECT_TRUE(ring.push(s.data(), s.size(), 0));
    EXPECT_FALSE(ring.push(s.data(), s.size(), 0));  // the consumer fell behind
    EXPECT_EQ(ring.overruns(), 1);
    for (int i = 0; i < 3; ++i) ring.pop();
    EXPECT_TRUE(ring.push(s.data(), s.size(), 0));
    ASSERT_NE(ring.front(), nullptr);
    EXPECT_EQ(ring.front()->first, 16);  // samples 12..15 were lost, and the index says so
}

TEST(CaptureRing, ProducerAndConsumerThreadsSeeEverySampleInOrderOrACountedLoss) {
    CaptureRing ring(16, 48000.0);
    constexpr long kPushes = 200000;
    std::atomic<bool> done{false};
    std::thread producer([&] {
        std::vector<float> block(7);
        for (long p = 0; p < kPushes; ++p) {
            for (std::size_t i = 0; i < block.size(); ++i) block[i] = float((p * 7 + long(i)) % 1000);
            ring.push(block.data(), block.size(), double(p));
        }
        done = true;
    });
    long long expected = 0, lost = 0, seen = 0;
    bool inOrder = true;
    for (;;) {
        const bool last = done.load();  // read before the ring: an empty ring after it is final
        const CaptureBlock* b = ring.front();
        if (!b) {
            if (last) break;
            std::this_thread::yield();
            continue;
        }
        if (b->first < expected) inOrder = false;
        lost += b->first - expected;
        for (std::size_t i = 0; i < b->count; ++i)
            if (b->samples[i] != float((b->first + long(i)) % 1000)) inOrder = false;
        seen += (long long)b->count;
        expected = b->first + (long long)b->count;
        ring.pop();
    }
    producer.join();
    lost += kPushes * 7 - expected;  // pushes lost after the last block kept
    EXPECT_TRUE(inOrder);
    EXPECT_EQ(seen + lost, kPushes * 7);
    EXPECT_EQ(lost, ring.overruns() * 7);  // every lost sample was counted
    EXPECT_GT(seen, 0);
}

TEST(LiveJaw, RunningLoudLevelEqualsTheOfflineOneOnEveryPrefix) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> db(-30.0, 15.0);
    RunningLoudLevel live;
    std::vector<double> seen;
    for (int i = 0; i < 3000; ++i) {
        const double v = i % 97 == 0 ? -180.0 : db(rng);  // silent frames too (1e-9 floor)
        live.push(v);
        seen.push_back(v);
        ASSERT_EQ(live.level(), render::jawLoudDb(seen)) << "after " << seen.size() << " frames";
    }
}
