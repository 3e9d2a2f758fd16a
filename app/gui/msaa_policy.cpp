#include "msaa_policy.h"

namespace headmotion::gui {

int MsaaPolicy::samples(bool playing) const {
    if (forced_ >= 0) return forced_;
    return playing && dropped_ ? 0 : 4;
}

void MsaaPolicy::frameDone(double seconds, bool playing) {
    if (forced_ >= 0) return;
    if (!playing) {  // the next playback measures afresh
        dropped_ = false;
        seen_ = counted_ = 0;
        sum_ = 0;
        return;
    }
    if (dropped_ || ++seen_ <= kWarmUpFrames) return;
    sum_ += seconds;
    if (++counted_ < kWindowFrames) return;
    // Blocks of frames rather than a running mean: a machine that gets busier later in the
    // playback still drops it.
    if (sum_ / counted_ > 1.0 / minFps_) dropped_ = true;
    counted_ = 0;
    sum_ = 0;
}

}  // namespace headmotion::gui
