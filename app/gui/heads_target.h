// Where the heads are drawn: a framebuffer the size of the heads' region only, 4x MSAA or
// single-sampled (render::OffscreenTarget), resolved into a kept single-sampled picture that is
// then copied into the window. The window itself has no multisampling (llvmpipe's cost of
// clearing, drawing ImGui into and resolving a full-window MSAA buffer was ~40 ms a frame at
// 1600x900).
//
// Only the heads' boxes are resolved, the rest of the picture is filled with the background:
// at 1600x900 with 4 heads the whole-region resolve was 7 ms of CPU a frame.
//
// The kept picture is reused while the heads look the same (`holds`): paused, or while the
// experiment trains, the heads cost one copy a frame instead of a 4x MSAA render.
#pragma once
#include <memory>
#include <vector>

#include "renderer.h"

namespace headmotion::gui {

class HeadsTarget {
public:
    // True when the kept picture was drawn from exactly `key` (see HeadsView::Picture::key).
    bool holds(const std::vector<float>& key) const { return valid_ && key == key_; }
    // Binds a width x height framebuffer with `samples` (0 or 4; re-made when size or samples
    // change) and clears it to `background`, for a new picture of `key`.
    void begin(int width, int height, int samples, std::vector<float> key, const glm::vec3& background);
    // Resolves what was drawn inside `boxes` (y from the top) into the kept picture; the rest
    // of it is the background.
    void finish(const std::vector<render::Viewport>& boxes);
    // Copies the kept picture into `destination` (the window's framebuffer 0, or an offscreen
    // one; fbHeight tall) at `area` (y from the top).
    void present(const render::Viewport& area, int fbHeight, unsigned destination = 0) const;

private:
    std::unique_ptr<render::OffscreenTarget> target_;
    int samples_ = -1;  // as asked: the target may have clamped it to GL_MAX_SAMPLES
    std::vector<float> key_;
    bool valid_ = false;
};

}  // namespace headmotion::gui
