// The GUI's picture without a window: drawFrame into an offscreen framebuffer on the current
// GL context (EGL or OSMesa for `headmotion screenshot`), saved as a PNG. Makes and shuts down its own
// ImGui context and OpenGL3 backend.
//
//   render::HeadlessGl gl;
//   bool ok = gui::saveOffscreenFrame(app, 12.5, "", -1, 1600, 900, "gui.png");
#pragma once
#include <cstdio>
#include <string>

#include "app_state.h"

namespace headmotion::gui {

// Draws `app` at time t with the head `head` (empty: the default) at level of detail `lod`
// (see openHeads) into a width x height picture and writes `path` (saveScreenshot: one
// "viewport ..." line per head on `layout`). false when the file cannot be written.
bool saveOffscreenFrame(AppState& app, double t, const std::string& head, double lod, int width, int height, const std::string& path,
                        std::FILE* layout = stdout);

}  // namespace headmotion::gui
