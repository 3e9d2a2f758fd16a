// How a frame reaches the window: the heads' kept picture copied into its region, ImGui drawn
// over it, and the rest of the window (the panel) copied from a canvas that keeps ImGui's
// picture from frame to frame and is redrawn only where DrawDamage finds a change. While
// playing, the panel's plots cost only their moving playheads: on llvmpipe drawing the whole
// panel again (about 1.1 million blended pixels at 1600x900) cost as much as the four heads.
// Inside a changed rectangle everything is drawn again from the bottom up (the clear colour,
// then every ImGui draw list clipped to it), so the canvas always equals a full redraw.
//
//   FrameCanvas canvas;
//   ImGui::Render();
//   canvas.compose(headsTarget, area, *ImGui::GetDrawData(), fbWidth, fbHeight, 0);  // before the swap
#pragma once
#include <cstdint>
#include <vector>

#include <imgui.h>

#include "draw_damage.h"
#include "heads_target.h"
#include "renderer.h"

namespace headmotion::gui {

class FrameCanvas {
public:
    FrameCanvas() = default;
    FrameCanvas(const FrameCanvas&) = delete;
    FrameCanvas& operator=(const FrameCanvas&) = delete;
    ~FrameCanvas();

    // The whole frame into `destination` (fbWidth x fbHeight): `heads`' picture at `area` (y from
    // the top) when it has one, else the clear colour, and ImGui's `data` over everything.
    void compose(HeadsTarget& heads, const render::Viewport& area, ImDrawData& data, int fbWidth, int fbHeight, unsigned destination);
    // The canvas rectangles the last compose redrew (framebuffer pixels, y from the top).
    const std::vector<render::Viewport>& redrawn() const { return redrawn_; }
    static constexpr float kClear[3] = {0.10f, 0.10f, 0.11f};

private:
    unsigned fbo_ = 0, colour_ = 0;
    int width_ = 0, height_ = 0;
    DrawDamage damage_;
    render::Viewport area_;  // the heads' region the canvas was last drawn around
    std::vector<render::Viewport> redrawn_;
};

// The parts of each of `rects` outside `cover` (each split into at most four pieces).
std::vector<render::Viewport> subtractRect(const std::vector<render::Viewport>& rects, const render::Viewport& cover);
// ImGui's `data` drawn into the bound framebuffer inside `rect` only (framebuffer pixels, y from
// the top): every command's clip rectangle is cut to it for the call and then put back.
void renderDrawDataInside(ImDrawData& data, const render::Viewport& rect);

}  // namespace headmotion::gui
