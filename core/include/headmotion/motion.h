// Head motion as the rest of the pipeline sees it: rotation vectors (axis * angle, radians) at a
// fixed rate (100 Hz), frames as columns, with a per-frame validity mask, and the alignment of a
// take's audio and motion durations.
//
//   MotionTrack head = loadMotion("take.bvh");                       // Head joint, 100 Hz
//   MotionTrack rel  = loadMotion("take.bvh", "Head", "Neck");       // relative to the neck
//   MotionTrack csv  = loadMotion("rot.csv");      // "time,rx,ry,rz" or a marker CSV
//   Alignment a = alignDurations(audio.duration(), head.duration());
//   head = trimFrames(head, Eigen::Index(std::floor(a.commonSeconds * head.rate + 1e-6)));
//
// Rotation vectors are relative to the take's mean orientation (rotation.h: log(mean^-1 * q)),
// so a still head is the zero vector and the three components are rotations about the head's
// own mean x, y, z axes.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/frame_rate.h"

namespace headmotion {

// Audio and motion durations further apart than this are reported as a mismatch.
constexpr double kDurationTolerance = 0.1;
// Longest take accepted anywhere (48 hours): larger declared sizes are rejected before allocating.
constexpr double kMaxTakeSeconds = 48.0 * 3600.0;

struct MotionTrack {
    double rate = kFrameRate;
    Eigen::Matrix3Xd rotvec;     // 3 x frames, radians
    std::vector<uint8_t> valid;  // one per frame; 0 marks a masked frame (e.g. a long marker gap)
    std::string source;          // file (and joint) it came from, for messages and exports
    double startSeconds = 0.0;   // time of frame 0 in the source's clock (CSV time column)
    double duration() const { return rate > 0 ? double(rotvec.cols()) / rate : 0.0; }
    Eigen::Index frames() const { return rotvec.cols(); }
    Eigen::Index validFrames() const;
};

// The first `frames` frames (all of them if there are fewer).
MotionTrack trimFrames(const MotionTrack& track, Eigen::Index frames);

struct Alignment {
    double audioSeconds = 0;
    double motionSeconds = 0;
    double commonSeconds = 0;    // min of the two: what the pipeline uses
    double mismatchSeconds = 0;  // |audio - motion|
    bool mismatchReported = false;  // mismatch > kDurationTolerance
};
Alignment alignDurations(double audioSeconds, double motionSeconds);
// One line for the user, e.g. "audio 68.80 s, motion 68.83 s: using 68.80 s".
std::string describe(const Alignment& alignment);

// Loads head motion from any supported file, dispatching on its content:
//   *.bvh                      -> readBvh + headMotion(joint, relativeTo, rate)
//   CSV with rx, ry, rz columns -> readRotationCsv (joint/relativeTo must be default)
//   other CSV                   -> readMarkerCsv(rate)  (time + x,y,z per marker)
// InputError naming the file for anything it cannot read; UsageError if joint/relativeTo are
// given for a CSV. When `notes` is given it receives one line per thing the user should know
// (marker gaps left uninterpolated, masked frames), for the CLI to print.
MotionTrack loadMotion(const std::string& path, const std::string& joint = "Head",
                       const std::string& relativeTo = "", double rate = kFrameRate,
                       std::vector<std::string>* notes = nullptr);

// Writes time,rx,ry,rz,valid (CSV, or .npy by extension) through writeMotionCsv.
void writeMotionTable(const std::string& path, const MotionTrack& track);

}  // namespace headmotion
