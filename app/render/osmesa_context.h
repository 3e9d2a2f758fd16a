// A headless OpenGL 3.3+ core context through OSMesa (llvmpipe): no window system, no display.
// Loads gl.h's table from OSMesaGetProcAddress. Chosen through headless_gl.h, beside EGL;
// tests make one directly.
//
//   OsMesaContext gl;          // current on this thread until destroyed
//   HeadRenderer heads(...);   // any GL from here on
#pragma once
#include <vector>

namespace headmotion::render {

class OsMesaContext {
public:
    // Throws std::runtime_error when OSMesa cannot make a 3.3 core context.
    OsMesaContext();
    ~OsMesaContext();
    OsMesaContext(const OsMesaContext&) = delete;
    OsMesaContext& operator=(const OsMesaContext&) = delete;

private:
    void* context_ = nullptr;
    std::vector<unsigned char> buffer_;  // the (tiny) default framebuffer; we draw into FBOs
};

}  // namespace headmotion::render
