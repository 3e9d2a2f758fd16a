// The heads' multisampling, frame by frame. Forced (--msaa 0 or 4) it is that. In auto it is
// 4x MSAA unless, while playing, the frames drawn with it come slower than `minFps`: then the
// heads are single-sampled until playback stops, and the paused picture is drawn with 4x again.
// (llvmpipe, 4 heads at 1600x900 on 2 cores: 26 frames/s with 4x, 44 without; a GPU
// keeps 4x.) GL-free.
//
//   MsaaPolicy msaa(-1, 30.0);
//   const int samples = msaa.samples(playing);   // draw this frame with it
//   msaa.frameDone(secondsSinceLastFrame, playing);            // after it
#pragma once

namespace headmotion::gui {

class MsaaPolicy {
public:
    // forced: 0 or 4, or -1 for auto.
    explicit MsaaPolicy(int forced = -1, double minFps = 30.0) : forced_(forced), minFps_(minFps) {}
    int samples(bool playing) const;
    // One frame drawn with samples(playing), `seconds` after the one before.
    void frameDone(double seconds, bool playing);
    bool automatic() const { return forced_ < 0; }

    // Frames measured per decision, after the first few of a playback (which compile shaders
    // and fill caches) are skipped.
    static constexpr int kWarmUpFrames = 3, kWindowFrames = 10;

private:
    int forced_;
    double minFps_;
    bool dropped_ = false;  // for the rest of this playback
    int seen_ = 0;          // 4x frames of this playback so far
    int counted_ = 0;
    double sum_ = 0;
};

}  // namespace headmotion::gui
