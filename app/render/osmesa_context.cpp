#include "osmesa_context.h"

#include <stdexcept>

#include <GL/osmesa.h>

#include "gl_loader.h"

namespace headmotion::render {

OsMesaContext::OsMesaContext() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context (is libosmesa6 installed?)");
    buffer_.assign(16 * 16 * 4, 0);
    if (!OSMesaMakeCurrent(ctx, buffer_.data(), GL_UNSIGNED_BYTE, 16, 16)) {
        OSMesaDestroyContext(ctx);
        throw std::runtime_error("OSMesa: cannot make the context current");
    }
    try {
        loadGl(OSMesaGetProcAddress, "OSMesa");
    } catch (...) {
        OSMesaDestroyContext(ctx);
        throw;
    }
    context_ = ctx;
}

OsMesaContext::~OsMesaContext() {
    if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

}  // namespace headmotion::render
