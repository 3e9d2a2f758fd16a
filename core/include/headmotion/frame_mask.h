// Which frames of a track count: one entry per frame, nonzero = use the frame (e.g. speaking),
// an empty mask = every frame. Shared by the tracks that carry it (motion_csv.h), the scores
// that read it (metrics.h) and the training that selects frames by it (models.h).
#pragma once
#include <cstdint>
#include <vector>

namespace headmotion {

using FrameMask = std::vector<uint8_t>;

}  // namespace headmotion
