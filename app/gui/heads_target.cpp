#include "heads_target.h"

#include "gl.h"

namespace headmotion::gui {

namespace {
void makeTarget(int width, int height, int samples, unsigned& fbo, unsigned& colour, unsigned& depth, bool withDepth) {
    glGenRenderbuffers(1, &colour);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    if (withDepth) {
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    if (withDepth) glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
}
}  // namespace

HeadsTarget::~HeadsTarget() { release(); }

void HeadsTarget::release() {
    for (unsigned* f : {&msaaFbo_, &fbo_})
        if (*f) glDeleteFramebuffers(1, f);
    for (unsigned* r : {&msaaColour_, &msaaDepth_, &colour_, &depth_})
        if (*r) glDeleteRenderbuffers(1, r);
    msaaFbo_ = msaaColour_ = msaaDepth_ = fbo_ = colour_ = depth_ = 0;
    width_ = height_ = 0;
    samples_ = -1;
    valid_ = false;
}

void HeadsTarget::begin(int width, int height, int samples, std::vector<float> key, const glm::vec3& background) {
    if (width != width_ || height != height_ || samples != samples_) {
        release();
        width_ = width;
        height_ = height;
        samples_ = samples;
        // Single-sampled: the picture is drawn straight into the kept framebuffer, with depth.
        makeTarget(width, height, 0, fbo_, colour_, depth_, samples == 0);
        if (samples > 0) makeTarget(width, height, samples, msaaFbo_, msaaColour_, msaaDepth_, true);
    }
    key_ = std::move(key);
    valid_ = false;
    glBindFramebuffer(GL_FRAMEBUFFER, samples_ > 0 ? msaaFbo_ : fbo_);
    glViewport(0, 0, width, height);
    glClearColor(background.r, background.g, background.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void HeadsTarget::finish() {
    if (samples_ > 0) {
        glBindFramebuffer(GL_READ_FRAMEBUFFER, msaaFbo_);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
        glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    valid_ = true;
}

void HeadsTarget::present(const render::Viewport& area, int fbHeight, unsigned destination) const {
    if (!valid_) return;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, destination);
    const int y0 = fbHeight - area.y - area.height;
    glBlitFramebuffer(0, 0, width_, height_, area.x, y0, area.x + width_, y0 + height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace headmotion::gui
