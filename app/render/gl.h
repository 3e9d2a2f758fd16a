// The OpenGL header for every GL source in app/render. The entry points are called directly
// (GL_GLEXT_PROTOTYPES), so the library has no loader of its own: the headless executable links
// libOSMesa, which exports every GL 4.5 core function, and a windowed executable links libGL
// (glvnd), which exports them too. Never link both into one executable.
#pragma once
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
