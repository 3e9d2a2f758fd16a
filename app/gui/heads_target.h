// Where the heads are drawn: a framebuffer the size of the heads' region only, 4x MSAA or
// single-sampled, resolved into a kept single-sampled picture that is then copied into the
// window. The window itself has no multisampling (llvmpipe's cost of clearing, drawing ImGui
// into and resolving a full-window MSAA buffer was ~40 ms a frame at 1600x900).
//
// The kept picture is reused while the heads look the same (`holds`): paused, or while the
// experiment trains, the heads cost one copy a frame instead of a 4x MSAA render (measured
// at 1600x900 on llvmpipe: an empty MSAA clear + resolve alone was 12 ms of CPU a frame).
#pragma once
#include <vector>

#include "renderer.h"

namespace headmotion::gui {

class HeadsTarget {
public:
    HeadsTarget() = default;
    ~HeadsTarget();
    HeadsTarget(const HeadsTarget&) = delete;
    HeadsTarget& operator=(const HeadsTarget&) = delete;

    // True when the kept picture was drawn from exactly `key` (see HeadsView::pictureKey).
    bool holds(const std::vector<float>& key) const { return valid_ && key == key_; }
    // Binds a width x height framebuffer with `samples` (0 or 4; re-made when size or samples
    // change) and clears it to `background`, for a new picture of `key`.
    void begin(int width, int height, int samples, std::vector<float> key, const glm::vec3& background);
    // Resolves what was drawn into the kept picture.
    void finish();
    // Copies the kept picture into `destination` (the window's framebuffer 0, or an offscreen
    // one; fbHeight tall) at `area` (y from the top).
    void present(const render::Viewport& area, int fbHeight, unsigned destination = 0) const;

private:
    void release();
    int width_ = 0, height_ = 0, samples_ = -1;
    unsigned msaaFbo_ = 0, msaaColour_ = 0, msaaDepth_ = 0;  // samples > 0 only
    unsigned fbo_ = 0, colour_ = 0, depth_ = 0;              // the kept picture
    std::vector<float> key_;
    bool valid_ = false;
};

}  // namespace headmotion::gui
