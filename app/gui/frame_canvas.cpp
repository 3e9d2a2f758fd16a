#include "frame_canvas.h"

#include <algorithm>

#include <imgui_impl_opengl3.h>

#include "gl.h"

namespace headmotion::gui {

using render::Viewport;

namespace {
bool sameRect(const Viewport& a, const Viewport& b) { return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height; }
}  // namespace

FrameCanvas::~FrameCanvas() {
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (colour_) glDeleteRenderbuffers(1, &colour_);
}

std::vector<Viewport> subtractRect(const std::vector<Viewport>& rects, const Viewport& c) {
    std::vector<Viewport> out;
    for (const Viewport& r : rects) {
        const int x0 = std::max(r.x, c.x), x1 = std::min(r.x + r.width, c.x + c.width);
        const int y0 = std::max(r.y, c.y), y1 = std::min(r.y + r.height, c.y + c.height);
        if (x1 <= x0 || y1 <= y0) {
            out.push_back(r);
            continue;
        }
        auto add = [&](int ax, int ay, int bx, int by) {
            if (bx > ax && by > ay) out.push_back({ax, ay, bx - ax, by - ay});
        };
        add(r.x, r.y, r.x + r.width, y0);             // above
        add(r.x, y1, r.x + r.width, r.y + r.height);  // below
        add(r.x, y0, x0, y1);                         // left
        add(x1, y0, r.x + r.width, y1);               // right
    }
    return out;
}

void renderDrawDataInside(ImDrawData& data, const Viewport& r) {
    const float sx = data.FramebufferScale.x, sy = data.FramebufferScale.y;
    const ImVec4 cut(data.DisplayPos.x + float(r.x) / sx, data.DisplayPos.y + float(r.y) / sy, data.DisplayPos.x + float(r.x + r.width) / sx,
                     data.DisplayPos.y + float(r.y + r.height) / sy);
    std::vector<ImVec4> clips;
    for (int l = 0; l < data.CmdListsCount; ++l)
        for (ImDrawCmd& cmd : data.CmdLists[l]->CmdBuffer) {
            clips.push_back(cmd.ClipRect);
            const ImVec4 c = cmd.ClipRect;
            cmd.ClipRect = ImVec4(std::max(c.x, cut.x), std::max(c.y, cut.y), std::min(c.z, cut.z), std::min(c.w, cut.w));
        }
    ImGui_ImplOpenGL3_RenderDrawData(&data);  // skips the commands left with an empty clip
    std::size_t k = 0;
    for (int l = 0; l < data.CmdListsCount; ++l)
        for (ImDrawCmd& cmd : data.CmdLists[l]->CmdBuffer) cmd.ClipRect = clips[k++];
}

void FrameCanvas::compose(HeadsTarget& heads, const Viewport& areaAsked, ImDrawData& data, int fbWidth, int fbHeight, unsigned destination) {
    const Viewport full{0, 0, fbWidth, fbHeight};
    const bool picture = heads.valid() && areaAsked.width > 0 && areaAsked.height > 0;
    const Viewport area = picture ? areaAsked : Viewport{};
    // The canvas: ImGui over the clear colour, kept outside the heads' region.
    std::vector<Viewport> rects = damage_.update(data);
    if (!fbo_ || width_ != fbWidth || height_ != fbHeight || !sameRect(area, area_)) {
        if (!fbo_) glGenFramebuffers(1, &fbo_), glGenRenderbuffers(1, &colour_);
        if (width_ != fbWidth || height_ != fbHeight) {
            glBindRenderbuffer(GL_RENDERBUFFER, colour_);
            glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, fbWidth, fbHeight);
            glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
            width_ = fbWidth, height_ = fbHeight;
        }
        rects = {full};
    }
    area_ = area;
    redrawn_ = subtractRect(rects, area);
    const std::vector<Viewport> outside = subtractRect({full}, area);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, fbWidth, fbHeight);
    glClearColor(kClear[0], kClear[1], kClear[2], 1.0f);
    for (const Viewport& r : redrawn_) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(r.x, fbHeight - r.y - r.height, r.width, r.height);
        glClear(GL_COLOR_BUFFER_BIT);
        glDisable(GL_SCISSOR_TEST);
        renderDrawDataInside(data, r);
    }
    // The window: the canvas outside the heads' region, the heads' picture and ImGui over it inside.
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, destination);
    glDisable(GL_SCISSOR_TEST);
    for (const Viewport& r : outside) {
        const int y = fbHeight - r.y - r.height;
        glBlitFramebuffer(r.x, y, r.x + r.width, y + r.height, r.x, y, r.x + r.width, y + r.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    if (picture) {
        heads.present(area, fbHeight, destination);
        glBindFramebuffer(GL_FRAMEBUFFER, destination);
        glViewport(0, 0, fbWidth, fbHeight);
        renderDrawDataInside(data, area);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, destination);
}

}  // namespace headmotion::gui
