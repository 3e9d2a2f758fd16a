#include "gl.h"  // first: it must precede any other GL header

#include "headless_gl.h"

#include <stdexcept>

#include "anti_aliasing.h"
#include "egl_context.h"
#include "headmotion/error.h"
#include "renderer.h"
#include "osmesa_context.h"

namespace headmotion::render {

const char* glChoiceName(GlChoice choice) {
    switch (choice) {
    case GlChoice::kAuto: return "auto";
    case GlChoice::kEgl: return "egl";
    case GlChoice::kOsMesa: return "osmesa";
    }
    return "auto";
}

bool parseGlChoice(const std::string& text, GlChoice& choice) {
    for (GlChoice c : {GlChoice::kAuto, GlChoice::kEgl, GlChoice::kOsMesa})
        if (text == glChoiceName(c)) {
            choice = c;
            return true;
        }
    return false;
}

HeadlessGl::HeadlessGl(GlChoice choice) {
    if (choice != GlChoice::kOsMesa) {
        try {
            egl_ = std::make_unique<EglContext>();
        } catch (const std::runtime_error& e) {
            if (choice == GlChoice::kEgl) throw InputError(std::string("--gl egl: ") + e.what());
            autoReason_ = e.what();
        }
        if (egl_ && choice == GlChoice::kAuto && isSoftwareRenderer(egl_->renderer())) {
            autoReason_ = "EGL's renderer is software";
            egl_.reset();
        }
        if (egl_) {
            path_ = GlChoice::kEgl;
            renderer_ = egl_->renderer();
            return;
        }
    }
    osmesa_ = std::make_unique<OsMesaContext>();
    path_ = GlChoice::kOsMesa;
    renderer_ = glRenderer();
}

HeadlessGl::~HeadlessGl() = default;

std::string HeadlessGl::description() const {
    std::string d = std::string(path_ == GlChoice::kEgl ? "EGL" : "OSMesa") + " (" + renderer_;
    if (!autoReason_.empty()) d += "; auto: " + autoReason_;
    return d + ")";
}

}  // namespace headmotion::render
