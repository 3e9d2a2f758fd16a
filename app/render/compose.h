// The GL-free parts of a rendered frame: where each head goes, how far the jaw opens with the
// audio, and the labels drawn into the finished pixels.
//
//   auto cells = gridLayout(4, 1280, 720);                   // 2x2 for 16:9
//   auto jaw = jawFromAudio(speech.analysis, 25.0, frames);  // one weight per video frame
//   drawLabel(rgba, 1280, 720, cells[0].x + 8, cells[0].y + 8, "gt", 2);
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/audio.h"
#include "renderer.h"

namespace headmotion::render {

// n cells of equal size covering a width x height frame, in rows, choosing the column count
// that makes the largest square fit in a cell (2x2 for four heads at 16:9). Cells are inset by `gap` pixels.
std::vector<Viewport> gridLayout(int n, int width, int height, int gap = 2);

// A rectangle inside `viewport` (from the top) that holds every pixel of the head drawn with
// `camera` at rotation `rotvec`: the rest bounds' corners, unturned and turned about the pivot,
// projected (a skinned vertex blends the two, so it stays inside), plus a 4% and `margin`-pixel
// allowance for morphs. The whole viewport when a corner is behind the camera.
Viewport headScreenRect(const HeadModel& model, const Camera& camera, const glm::vec3& rotvec, const Viewport& viewport,
                        int margin = 3);

// The projected height in pixels of the head's rest bounds (HeadModel::headBounds) in a
// viewport `height` pixels tall, the measure a level of detail is chosen by (lodRatioForHeight
// in head_model.h).
float headPixelHeight(const HeadModel& model, const Camera& camera, int height);

// The jawOpen weight (0..maxOpen) per video frame from the short-time energy of `audio`
// (mixed to mono): RMS over a 40 ms window centred on each frame time (frameEnergyDb,
// streaming.h, which a live stream gives per frame), in dB relative to the loud end of the take
// (its 98th percentile), mapped linearly from -35 dB (closed) to 0 dB (maxOpen). The same for
// every head, so it does not favour any system.
std::vector<float> jawFromAudio(const Signal& audio, double fps, long frames, float maxOpen = 0.6f);
// Its two steps, for a live stream's frames (StreamFrame::energyDb): the loud end of a set of
// frames' dB (the 98th percentile, at least -80 dB), and one frame's jawOpen weight against it.
inline constexpr double kJawLoudFraction = 0.98, kJawFloorDb = -80.0, kJawRangeDb = 35.0;  // the mapping's numbers
double jawLoudDb(const std::vector<double>& db);
float jawFromEnergy(double db, double loudDb, float maxOpen = 0.6f);

// Light lines in the gaps between cells (the frame was cleared whole, gaps included).
void drawSeparators(std::vector<uint8_t>& rgba, int width, int height, const std::vector<Viewport>& cells);

// White text with a dark shadow into an RGBA image (top row first); stb_easy_font glyphs,
// each font pixel drawn as scale x scale pixels. Clipped to the image.
void drawLabel(std::vector<uint8_t>& rgba, int width, int height, int x, int y, const std::string& text, int scale);

}  // namespace headmotion::render
