// The viewer's live mode: samples from a CaptureSource (live_capture.h: a microphone, or a file
// in real time) through the core's MotionStream (streaming.h, the offline path run block by
// block) into the heads, as they come.
//
//   LiveSession live(std::move(source), "out/experiment/models", {});
//   each window frame:  live.pump(app.session);  draw at live.shownTime();  swap;  live.presented(steadySeconds());
//   live.save("take-dir");                      // the captured WAV and each system's motion CSV
//
// The heads: M_MFCC and M_CCCAE, and with `postfilter` their post-filtered versions, each
// showing the newest frame the stream has finished (the post-filtered ones from a second stream,
// so they do not hold the others back by their 49-frame window); the jaw from the stream's
// energy, normalised as the offline viewer's (compose.h jawFromEnergy) against the loud end of the
// energies so far.
//
// Latency, per frame on screen: from the capture time (live_capture.h) of the newest sample the
// shown frame of the first stream depends on (MotionStream::frameDependsOnInputBefore) to the moment
// presented() is called, right after the buffer swap. The motion lag is from the capture time of
// the sample at the shown frame's own time (t / 100 s) to the same moment: the latency plus the
// stream's look-ahead. Both are taken once per motion frame, when it first comes on screen; the
// recording's frames.csv holds them for every such frame.
#pragma once
#include <deque>
#include <functional>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "live_capture.h"
#include "session.h"

namespace headmotion {
struct ModelSet;
struct StreamFrame;
}

namespace headmotion::gui {

struct LiveOptions {
    bool postfilter = false;  // also the post-filtered heads
    // Future frames the regression sees; kPaperLookahead (streaming.h, -1) its own context, 25,
    // the paper's model; fewer is NOT the paper's model.
    int lookahead = -1;
};

// The loud end of the energies so far, the same order statistic as jawLoudDb (compose.h)
// over the frames pushed, kept in two heaps.
class RunningLoudLevel {
public:
    void push(double db);
    double level() const;

private:
    std::priority_queue<double> low_;  // the k + 1 smallest, the statistic on top
    std::priority_queue<double, std::vector<double>, std::greater<double>> high_;  // the rest
};

struct LiveStats {
    long long overruns = 0, underruns = 0;  // CaptureSource's
    long framesShown = 0;                   // window frames presented while live
    long motionFramesShown = 0;             // of them, those that brought a new motion frame (the latencies' frames)
    double seconds = 0;                     // since the first of them
    double framesPerSecond = 0;
    long motionFrames = 0;                  // frames the first stream has finished
    double latency = 0, lag = 0;            // of the last frame on screen (s)
    double p50 = 0, p95 = 0, p99 = 0;       // latency percentiles over every frame on screen
    double lookaheadSeconds = 0;            // the first stream's StreamDelays::totalSeconds
};

class LiveSession {
public:
    // Loads DIR/models (InputError naming the file); `source` already delivering.
    LiveSession(std::unique_ptr<CaptureSource> source, const std::string& modelsDir, const LiveOptions& options);
    ~LiveSession();

    // Takes every block the source delivered through the streams (at the source's end, flushes
    // them) and puts the newest motion and jaw into `session`'s tracks (built on the first call).
    void pump(Session& session);
    // The time the heads show: the first stream's newest frame (s on the capture's time axis).
    double shownTime() const;
    // The frame drawn at shownTime() is on screen now (steady_clock seconds), with the heads'
    // poses as drawn (system id, rotation vector; frame.h DrawnFrame::poses).
    void presented(double now, const std::vector<std::pair<std::string, glm::vec3>>& poses);
    LiveStats stats() const;
    const CaptureSource& source() const { return *source_; }
    const LiveOptions& options() const { return options_; }
    // The file source played to its end and every frame is out.
    bool ended() const { return flushed_; }
    // Writes into `dir` (made if missing): audio.wav (the captured samples, float WAV at the
    // device rate), <system>.csv per system (the motion CSV predict writes: time, rx, ry, rz,
    // speaking by the experiment's VAD, take), and frames.csv (per frame on screen: present_s
    // on the capture's time axis, frame, latency_s, lag_s, and <system>_rx, _ry, _rz as drawn).
    // Atomic per file.
    void save(const std::string& dir) const;
    std::vector<std::string> systems() const;

private:
    struct Group;  // one MotionStream and its systems' frames
    std::unique_ptr<CaptureSource> source_;
    LiveOptions options_;
    std::unique_ptr<ModelSet> models_;
    std::vector<std::unique_ptr<Group>> groups_;
    std::vector<float> captured_;
    struct BlockTime {
        long long first;
        double captureTime;
    };
    std::deque<BlockTime> blockTimes_;  // of the blocks pushed, the last few seconds
    double origin_ = -1;                // the capture time of sample 0
    double captureTime(long long sample) const;
    RunningLoudLevel loud_;
    std::vector<double> energyDb_;
    std::vector<float> jaw_;
    bool flushed_ = false;
    bool built_ = false;
    long long gapSamples_ = 0;  // samples the ring dropped (overruns), filled with silence
    // Frames on screen.
    struct Shown {
        double present, latency, lag;
        long frame;
        std::vector<float> poses;  // rx, ry, rz per system (systems() order) as drawn; NaN when hidden
    };
    std::vector<Shown> shown_;
    double firstPresent_ = -1, lastPresent_ = -1;
    long windowFrames_ = 0;  // window frames presented (a motion frame may stay on screen for several)
    void onFrames(Group& g, const std::vector<StreamFrame>& frames);
};

}  // namespace headmotion::gui
