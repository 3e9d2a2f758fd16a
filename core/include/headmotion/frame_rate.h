// The pipeline's one frame rate. Speech features (a 10 ms shift on the 4 kHz analysis signal),
// head motion, predictions and every time column of the project's files run at 100 frames per
// second, the paper's motion-capture rate, so frame t of any of them sits at t / kFrameRate s.
#pragma once

namespace headmotion {

constexpr int kFrameRate = 100;                             // frames per second
constexpr double kFrameSeconds = 1.0 / double(kFrameRate);  // the step between frames (10 ms)

}  // namespace headmotion
