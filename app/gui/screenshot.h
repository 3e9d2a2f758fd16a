// Reading the window's back buffer into a PNG (for --frames N --screenshot P.png).
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "heads_view.h"

namespace headmotion::gui {

// Reads the finished frame (the window's back buffer before the swap, or colour attachment 0 of
// `framebuffer` when it is not 0), writes `path`, and prints on `layout` one line per head,
// "viewport ID X Y W H" (the system id; pixels, y from the top), so tests can check each head
// drew, then "PATH: WxH". false (with a message on stderr) when the file cannot be written.
bool saveScreenshot(const std::string& path, int width, int height, const std::vector<LabelledViewport>& heads,
                    unsigned framebuffer = 0, std::FILE* layout = stdout);

}  // namespace headmotion::gui
