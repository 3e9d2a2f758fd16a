#include "gl.h"  // first: it must precede any other GL header

#include "gl_loader.h"

#include <stdexcept>

namespace headmotion::render {

GlFunctions glFunctions;

void loadGl(GlProcAddress getProcAddress, const std::string& api) {
    GlFunctions loaded;
#define HEADMOTION_GL_LOAD(type, name)                                                               \
    loaded.name = reinterpret_cast<type>(getProcAddress("gl" #name));                                 \
    if (!loaded.name) throw std::runtime_error(api + ": the OpenGL context has no gl" #name);
    HEADMOTION_GL_FUNCTIONS(HEADMOTION_GL_LOAD)
#undef HEADMOTION_GL_LOAD
    glFunctions = loaded;
}

}  // namespace headmotion::render
