// A headless OpenGL 3.3 core context through EGL (Debian's libEGL, glvnd): on an EGL device
// (EGL_EXT_device_enumeration + EGL_EXT_platform_device; a GPU's before Mesa's software one),
// else on Mesa's surfaceless platform. No window system, no surface: we draw into FBOs. GL
// calls go through gl.h's table, loaded here with eglGetProcAddress, so they reach whichever
// vendor made the context (Mesa, NVIDIA).
//
// Destroying it leaves the EGL display initialised for the process (egl_context.cpp says why).
//
//   EglContext gl;             // current on this thread until destroyed; throws when EGL cannot
//   gl.renderer();             // "llvmpipe (LLVM 15.0.6, 256 bits)", "NVIDIA GeForce ..."
#pragma once
#include <string>

namespace headmotion::render {

class EglContext {
public:
    // Throws std::runtime_error("EGL: <what failed>"), one line, when no device or platform
    // gives a current 3.3 core context.
    EglContext();
    ~EglContext();
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    // The context's GL_RENDERER string.
    const std::string& renderer() const { return renderer_; }

private:
    void* display_ = nullptr;
    void* context_ = nullptr;
    std::string renderer_;
};

}  // namespace headmotion::render
