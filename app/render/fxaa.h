// Post-process anti-aliasing on the CPU: FXAA 3.11's quality path (Lottes 2011, preset 12: five
// search steps of 1, 1.5, 2, 4 and 12 pixels, subpixel 0.75, edge threshold 0.166, minimum
// 0.0833) applied to rectangles of an RGBA8 picture, e.g. the heads' boxes of a rendered frame.
// Deterministic (the same bytes in give the same bytes out, on any machine) and independent of
// GL, so `render`, `mushra` and the viewer (app/gui/heads_target.h) smooth silhouettes alike
// without llvmpipe's multisampling.
//
//   std::vector<uint8_t> rgba = ...;                     // width x height, rows top to bottom
//   render::fxaa(rgba, width, height, {{x, y, w, h}});   // in place, inside the boxes only
#pragma once
#include <cstdint>
#include <vector>

namespace headmotion::render {

struct FxaaBox {
    int x = 0, y = 0, width = 0, height = 0;  // pixels, y from the top; clipped to the picture
};

struct FxaaOptions {
    float subpix = 0.75f;             // how much sub-pixel aliasing is removed (FXAA's default)
    float edgeThreshold = 0.166f;     // local contrast, relative to the brightest neighbour, that counts as an edge
    float edgeThresholdMin = 0.0833f; // darkest contrast that counts (keeps dark regions untouched)
    int threads = 1;                  // threads sharing each box's rows; the result is the same for any count
};

// Filters the pixels inside `boxes` (every pixel once, boxes may overlap), reading only pixels
// inside the same box, so a box's result does not depend on what lies outside it. Alpha is kept.
void fxaa(std::vector<uint8_t>& rgba, int width, int height, const std::vector<FxaaBox>& boxes, const FxaaOptions& options = {});

}  // namespace headmotion::render
