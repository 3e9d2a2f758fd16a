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
        const GLubyte* name = glGetString(GL_RENDERER);
        renderer_ = name ? reinterpret_cast<const char*>(name) : "";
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
    target_->begin(background);
}

void HeadsTarget::finish(const std::vector<render::Viewport>& boxes) {
    // Single-sampled, the drawn picture is kept as it is; multisampled, its boxes are resolved.
    if (target_->samples() > 0) target_->resolve(boxes);
    picture_ = target_->samples() > 0 ? target_->resolvedFramebuffer() : target_->drawFramebuffer();
    // llvmpipe rasterises once flushed: the heads now, on its threads, while this thread builds
    // the panel. The filter reads them back later, in present.
    glFlush();
    if (antiAliasing() == render::AntiAliasing::kFxaa) unfiltered_ = boxes;
    valid_ = true;
    ++version_;
}

void HeadsTarget::filter(const std::vector<render::Viewport>& boxes) {
    const int W = target_->width(), H = target_->height();
    std::vector<FilterBox>& read = filterBoxes_;  // kept, so their pixels' memory is reused
    std::size_t n = 0;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, picture_);
    for (const render::Viewport& b : boxes) {
        const int x0 = std::max(0, b.x), x1 = std::min(W, b.x + b.width);
        const int y0 = std::max(0, b.y), y1 = std::min(H, b.y + b.height);
        if (x1 <= x0 || y1 <= y0) continue;
        if (n == read.size()) read.emplace_back();
        FilterBox& box = read[n++];
        box.x = x0, box.y = H - y1, box.w = x1 - x0, box.h = y1 - y0;
        box.rgba.resize(std::size_t(box.w) * box.h * 4);
        // Rows bottom to top, as GL reads them: the filter is the same either way up.
        glReadPixels(box.x, box.y, box.w, box.h, GL_RGBA, GL_UNSIGNED_BYTE, box.rgba.data());
    }
    read.resize(n);
    // Two threads a box, while llvmpipe's own are idle after the read-back.
    render::FxaaOptions options;
    options.threads = 2;
    for (FilterBox& b : read) render::fxaa(b.rgba, b.w, b.h, {{0, 0, b.w, b.h}}, options);
    int needW = 0, needH = 0;
    for (const FilterBox& b : read) needW = std::max(needW, b.w), needH = std::max(needH, b.h);
    if (!filterTexture_ || needW > filterWidth_ || needH > filterHeight_) {
        filterWidth_ = std::max(filterWidth_, needW), filterHeight_ = std::max(filterHeight_, needH);
        if (!filterTexture_) glGenTextures(1, &filterTexture_), glGenFramebuffers(1, &filterFbo_);
        glBindTexture(GL_TEXTURE_2D, filterTexture_);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, filterWidth_, filterHeight_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        glBindFramebuffer(GL_FRAMEBUFFER, filterFbo_);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, filterTexture_, 0);
    }
    // Back through a texture (the picture is a renderbuffer): upload, then copy into place.
    for (const FilterBox& b : read) {
        glBindTexture(GL_TEXTURE_2D, filterTexture_);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, b.w, b.h, GL_RGBA, GL_UNSIGNED_BYTE, b.rgba.data());
        glBindFramebuffer(GL_READ_FRAMEBUFFER, filterFbo_);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, picture_);
        glBlitFramebuffer(0, 0, b.w, b.h, b.x, b.y, b.x + b.w, b.y + b.h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void HeadsTarget::present(const render::Viewport& area, int fbHeight, unsigned destination) {
    if (!valid_) return;
    if (!unfiltered_.empty()) {
        filter(unfiltered_);
        unfiltered_.clear();
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, picture_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, destination);
    const int w = target_->width(), h = target_->height();
    const int y0 = fbHeight - area.y - area.height;
    glBlitFramebuffer(0, 0, w, h, area.x, y0, area.x + w, y0 + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace headmotion::gui
