// Filling gl.h's function table from the GL context just made current. Free of GL headers, so a
// context's maker can include it beside its own API's headers (OSMesa's, EGL's, GLFW's).
//
//   glfwMakeContextCurrent(window);
//   loadGl(glfwGetProcAddress, "GLFW");   // any GL from here on
#pragma once
#include <string>

namespace headmotion::render {

using GlProc = void (*)();
using GlProcAddress = GlProc (*)(const char* name);

// Looks up every function of the table with getProcAddress (the current context's API) and
// throws std::runtime_error("<api>: the OpenGL context has no glX") for the first it lacks;
// the table is then left as it was.
void loadGl(GlProcAddress getProcAddress, const std::string& api);

}  // namespace headmotion::render
