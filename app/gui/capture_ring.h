// The live mode's capture buffer: a lock-free single-producer single-consumer ring of sample
// blocks, each with the capture time of its first sample. The producer is an audio callback (or
// the --live-from pacer) that must never wait or allocate; the consumer is the window's thread.
//
//   CaptureRing ring(256);
//   ring.push(samples, n, adcTime);            // producer: false (and counted) when full
//   while (const CaptureBlock* b = ring.front()) { use(*b); ring.pop(); }  // consumer
//
// A push longer than kBlockSamples is split into blocks (the later ones' times moved on by the
// rate). A full ring drops the whole push and counts it in overruns(): the consumer fell behind.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <vector>

namespace headmotion::gui {

struct CaptureBlock {
    static constexpr std::size_t kBlockSamples = 512;
    long long first = 0;     // the stream's index of samples[0] (counted from the first push)
    double captureTime = 0;  // when samples[0] was captured, steady_clock seconds
    std::size_t count = 0;
    float samples[kBlockSamples];
};

class CaptureRing {
public:
    // capacity: blocks held at once (at least 2); rate: samples per second (for split blocks' times).
    CaptureRing(std::size_t capacity, double rate) : blocks_(capacity < 2 ? 2 : capacity), rate_(rate) {}

    // Producer. `captureTime` is the capture time of samples[0]. Returns false when the ring had
    // no room for the whole push (nothing of it is kept; the stream's index still moves on, so
    // the consumer sees the gap).
    bool push(const float* samples, std::size_t n, double captureTime) {
        const std::size_t needed = (n + CaptureBlock::kBlockSamples - 1) / CaptureBlock::kBlockSamples;
        const std::size_t head = head_.load(std::memory_order_relaxed), tail = tail_.load(std::memory_order_acquire);
        if (head - tail + needed > blocks_.size()) {
            overruns_.fetch_add(1, std::memory_order_relaxed);
            next_ += (long long)n;
            return false;
        }
        std::size_t at = head;
        for (std::size_t done = 0; done < n; ++at) {
            CaptureBlock& b = blocks_[at % blocks_.size()];
            b.count = std::min(CaptureBlock::kBlockSamples, n - done);
            b.first = next_ + (long long)done;
            b.captureTime = captureTime + double(done) / rate_;
            for (std::size_t i = 0; i < b.count; ++i) b.samples[i] = samples[done + i];
            done += b.count;
        }
        next_ += (long long)n;
        head_.store(at, std::memory_order_release);
        return true;
    }

    // Consumer: the oldest block, or null when empty; pop() releases it.
    const CaptureBlock* front() const {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        return tail == head_.load(std::memory_order_acquire) ? nullptr : &blocks_[tail % blocks_.size()];
    }
    void pop() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

    long long overruns() const { return overruns_.load(std::memory_order_relaxed); }
    std::size_t capacity() const { return blocks_.size(); }

private:
    std::vector<CaptureBlock> blocks_;
    double rate_;
    std::atomic<std::size_t> head_{0}, tail_{0};  // blocks pushed, popped (never wrap in practice)
    std::atomic<long long> overruns_{0};
    long long next_ = 0;  // producer only
};

}  // namespace headmotion::gui
