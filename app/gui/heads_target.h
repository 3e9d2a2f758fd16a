// The heads' 4x MSAA framebuffer, the size of the heads' region only: the window itself has no
// multisampling (llvmpipe's cost of clearing, drawing ImGui into and resolving a full-window MSAA
// buffer was ~40 ms a frame at 1600x900), and the heads are resolved into it with one blit.
#pragma once
#include "renderer.h"

namespace headmotion::gui {

class HeadsTarget {
public:
    HeadsTarget() = default;
    ~HeadsTarget();
    HeadsTarget(const HeadsTarget&) = delete;
    HeadsTarget& operator=(const HeadsTarget&) = delete;

    // Binds a width x height MSAA framebuffer (re-made when the size changes) and clears it.
    void begin(int width, int height);
    // Resolves it into `destination` (the window's framebuffer 0, or an offscreen one; fbHeight
    // tall) at `area` (y from the top).
    void finish(const render::Viewport& area, int fbHeight, unsigned destination = 0);

private:
    void release();
    int width_ = 0, height_ = 0;
    unsigned fbo_ = 0, colour_ = 0, depth_ = 0;
};

}  // namespace headmotion::gui
