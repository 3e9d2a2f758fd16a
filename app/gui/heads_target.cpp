#include "heads_target.h"

#include <algorithm>

#include "fxaa.h"
#include "gl.h"

namespace headmotion::gui {

HeadsTarget::~HeadsTarget() {
    if (filterFbo_) glDeleteFramebuffers(1, &filterFbo_);
    if (filterTexture_) glDeleteTextures(1, &filterTexture_);
}

render::AntiAliasing HeadsTarget::antiAliasing() const {
    if (resolved_ == render::AntiAliasing::kAuto) {
        renderer_ = render::glRenderer();
        resolved_ = render::resolveAntiAliasing(requested_, renderer_);
    }
    return resolved_;
}

std::string HeadsTarget::antiAliasingLine() const {
    const render::AntiAliasing used = antiAliasing();
    return render::antiAliasingLine(requested_, used, 4, renderer_);
}

void HeadsTarget::begin(int width, int height, std::vector<float> key, const glm::vec3& background) {
    const int samples = antiAliasing() == render::AntiAliasing::kMsaa ? 4 : 0;
    if (!target_ || target_->width() != width || target_->height() != height) {
        target_.reset();  // the old buffers go before the new ones are made
        target_ = std::make_unique<render::OffscreenTarget>(width, height, samples);
    }
    key_ = std::move(key);
    valid_ = false;
    background_ = background;
    target_->begin(background);
}

void HeadsTarget::finish(const std::vector<render::Viewport>& boxes) {
    const int W = target_->width(), H = target_->height();
    boxes_.clear();
    for (const render::Viewport& b : boxes) {
        const int x0 = std::max(0, b.x), x1 = std::min(W, b.x + b.width);
        const int y0 = std::max(0, b.y), y1 = std::min(H, b.y + b.height);
        if (x1 > x0 && y1 > y0) boxes_.push_back({x0, y0, x1 - x0, y1 - y0});
    }
    // Single-sampled, the drawn picture is kept as it is; multisampled, its boxes are resolved.
    if (target_->samples() > 0) target_->resolve(boxes_);
    picture_ = target_->samples() > 0 ? target_->resolvedFramebuffer() : target_->drawFramebuffer();
    // llvmpipe rasterises once flushed: the heads now, on its threads, while this thread builds
    // the panel. The filter reads them back later, in present.
    glFlush();
    unfiltered_ = antiAliasing() == render::AntiAliasing::kFxaa;
    valid_ = true;
    ++version_;
}

void HeadsTarget::filter() {
    const int W = target_->width(), H = target_->height();
    filterBoxes_.resize(boxes_.size());  // kept, so their pixels' memory is reused
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, picture_);
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
        const render::Viewport& b = boxes_[i];
        // Rows bottom to top, as GL reads them: the filter is the same either way up.
        filterBoxes_[i].resize(std::size_t(b.width) * b.height * 4);
        glReadPixels(b.x, H - b.y - b.height, b.width, b.height, GL_RGBA, GL_UNSIGNED_BYTE, filterBoxes_[i].data());
    }
    // Two threads a box, while llvmpipe's own are idle after the read-back.
    render::FxaaOptions options;
    options.threads = 2;
    for (std::size_t i = 0; i < boxes_.size(); ++i) render::fxaa(filterBoxes_[i], boxes_[i].width, boxes_[i].height, {{0, 0, boxes_[i].width, boxes_[i].height}}, options);
    // The filtered boxes go to a texture the picture's size, each at its place, and the picture
    // is read from there (present reads only the boxes).
    if (!filterTexture_ || filterWidth_ != W || filterHeight_ != H) {
        filterWidth_ = W, filterHeight_ = H;
        if (!filterTexture_) glGenTextures(1, &filterTexture_), glGenFramebuffers(1, &filterFbo_);
        glBindTexture(GL_TEXTURE_2D, filterTexture_);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, W, H, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        glBindFramebuffer(GL_FRAMEBUFFER, filterFbo_);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, filterTexture_, 0);
    }
    glBindTexture(GL_TEXTURE_2D, filterTexture_);
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
        const render::Viewport& b = boxes_[i];
        glTexSubImage2D(GL_TEXTURE_2D, 0, b.x, H - b.y - b.height, b.width, b.height, GL_RGBA, GL_UNSIGNED_BYTE, filterBoxes_[i].data());
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    picture_ = filterFbo_;
}

void HeadsTarget::present(const render::Viewport& area, int fbHeight, unsigned destination) {
    if (!valid_) return;
    if (unfiltered_) {
        filter();
        unfiltered_ = false;
    }
    // The background cleared, then only the heads' boxes copied: a blit costs llvmpipe a textured
    // draw a pixel, a clear next to nothing.
    const int H = target_->height();
    const int y0 = fbHeight - area.y - area.height;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, destination);
    glEnable(GL_SCISSOR_TEST);
    glScissor(area.x, y0, std::min(area.width, target_->width()), std::min(area.height, H));
    glClearColor(background_.r, background_.g, background_.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, picture_);
    for (const render::Viewport& b : boxes_) {
        const int gy = H - b.y - b.height;
        glBlitFramebuffer(b.x, gy, b.x + b.width, gy + b.height, area.x + b.x, y0 + gy, area.x + b.x + b.width, y0 + gy + b.height,
                          GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace headmotion::gui
