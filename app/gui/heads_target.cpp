#include "heads_target.h"

#include "gl.h"

namespace headmotion::gui {

void HeadsTarget::begin(int width, int height, int samples, std::vector<float> key, const glm::vec3& background) {
    if (!target_ || target_->width() != width || target_->height() != height || samples_ != samples) {
        target_.reset();
        samples_ = samples;  // the old buffers go before the new ones are made
        target_ = std::make_unique<render::OffscreenTarget>(width, height, samples);
    }
    key_ = std::move(key);
    valid_ = false;
    target_->begin(background);
}

void HeadsTarget::finish(const std::vector<render::Viewport>& boxes) {
    target_->resolve(boxes);
    valid_ = true;
}

void HeadsTarget::present(const render::Viewport& area, int fbHeight, unsigned destination) const {
    if (!valid_) return;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, target_->resolvedFramebuffer());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, destination);
    const int w = target_->width(), h = target_->height();
    const int y0 = fbHeight - area.y - area.height;
    glBlitFramebuffer(0, 0, w, h, area.x, y0, area.x + w, y0 + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace headmotion::gui
