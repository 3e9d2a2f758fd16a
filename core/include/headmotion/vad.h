// Speaking frames at 100 frames/s (the frames features.h makes: frame t = time t/100 s): the mask
// that training and the objective evaluation use (paper: "only frames where the target speaker
// speaks"). Either computed from the audio (voiceActivity) or read from a segments file.
//
// voiceActivity, our choices:
//   - frame level = 10 log10(mean square) of the 25 ms frame, in dB re full scale (floor -120);
//   - the take's noise floor = the 10th percentile of the frame levels (a take is rarely more
//     than 90 % speech), its speech level = the 95th percentile;
//   - a frame is active when its level is above
//       max(noise floor + aboveFloorDb, speech level - belowSpeechDb)
//     (the second term keeps a take with digital-silence pauses, whose floor is -120 dB, from
//     calling breath noise speech);
//   - hangover: a frame stays speaking for hangoverFrames (200 ms) after the last active frame,
//     which bridges stop closures and short pauses inside phrases;
//   - runs of speaking frames shorter than minSpeechFrames (100 ms) are dropped (clicks).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/audio.h"

namespace headmotion {

struct VadConfig {
    double aboveFloorDb = 12.0;
    double belowSpeechDb = 35.0;
    int hangoverFrames = 20;   // 200 ms
    int minSpeechFrames = 10;  // 100 ms
};

// One entry per frame (frameCount(samples)): 1 = speaking. The signal must be mono 4000 Hz
// (std::invalid_argument otherwise).
std::vector<uint8_t> voiceActivity(const Signal& mono4k, const VadConfig& config = {});

// A segments file: one "start,end" per line in seconds (comma, tab or spaces between; further
// fields such as an Audacity label are ignored); blank lines and lines starting with '#' are
// skipped; a first line that is not numeric is a header. Frame t is speaking when some segment
// has start <= t/100 < end; segments past the end are clipped to `frames`. InputError
// "<file>:line N: ..." for a field that is not a finite number, a negative time, or end < start;
// "<file>: ..." when it cannot be read.
std::vector<uint8_t> readSegments(const std::string& path, int frames);

// Fraction of frames on which two masks agree (sizes must match; std::invalid_argument).
double maskAgreement(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

}  // namespace headmotion
