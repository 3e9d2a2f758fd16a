// Which parts of the window a frame of Dear ImGui changes, so the frame loop redraws only those:
// on llvmpipe the panel's fill (its plots, about 1.1 million blended pixels at 1600x900) costs as
// much as the four heads, yet while playing only the playheads, the clock and the labels move.
//
// A frame's triangles are compared with the frame before as a multiset: each triangle is keyed
// by its three vertices (position, uv, colour), texture, clip rectangle and the index of its draw
// list (so a window that changes places in the stacking order counts as changed). Every triangle
// that appears or disappears contributes its bounding box (clipped, widened by a pixel for the
// anti-aliased fringe), and the boxes are merged into at most kMostRects rectangles. Inside them
// the caller redraws everything from the bottom up; outside them the last frame's pixels are
// still right. (A reordering of identical triangles within one list is not seen; ImGui does not
// produce one without changing some triangle.) GL-free.
//
//   DrawDamage damage;
//   ImGui::Render();
//   for (const render::Viewport& r : damage.update(*ImGui::GetDrawData())) ...redraw r...
#pragma once
#include <cstdint>
#include <vector>

#include <imgui.h>

#include "renderer.h"

namespace headmotion::gui {

class DrawDamage {
public:
    static constexpr int kMostRects = 6;
    // The rectangles (framebuffer pixels, y from the top, inside the display) that differ from
    // the frame given to the previous update; the whole display on the first frame, after
    // invalidate(), when the display's size or scale changed, or when a draw list has a callback.
    std::vector<render::Viewport> update(const ImDrawData& data);
    void invalidate() { valid_ = false; }

    // Merges boxes that touch or overlap (within `slack` pixels) until at most `most` are left,
    // each time joining the pair whose union adds the least area. Exposed for tests.
    static std::vector<render::Viewport> merge(std::vector<render::Viewport> boxes, int most, int slack = 8);

private:
    struct Triangle {
        std::uint64_t key;
        render::Viewport box;
        bool operator<(const Triangle& o) const { return key < o.key; }
    };
    std::vector<Triangle> last_, now_;
    bool valid_ = false;
    float width_ = 0, height_ = 0, scaleX_ = 0, scaleY_ = 0;
};

}  // namespace headmotion::gui
