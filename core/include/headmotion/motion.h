// Head motion, the project's one track type: a rotation vector (axis * angle, radians) per frame
// with the frame's time and its valid/speaking/take flags, as the head-motion CSV holds them
// (motion_csv.h); how loadMotion reads any motion file onto the frame grid; and the alignment of
// a take's audio and motion durations.
//
//   MotionTrack head = loadMotion("take.bvh");                       // head joint, 100 Hz grid
//   MotionTrack rel  = loadMotion("take.bvh", "Head", "Neck");       // relative to the neck
//   MotionTrack csv  = loadMotion("rot.csv");      // "time,rx,ry,rz" or a marker CSV
//   Alignment a = alignDurations(audio.duration(), head.duration());
//   head = trimFrames(head, Eigen::Index(std::floor(a.commonSeconds * head.rate + 1e-6)));
//
// Two kinds of track, one type: a grid track (rate > 0: time[i] = time[0] + i / rate, what the
// pipeline, lag and export take; made by gridTrack, loadMotion and onFrameGrid in markers.h) and
// rows as a file holds them (rate 0: readMotionCsv's predictions and ground truth, times as
// written, possibly of several takes).
//
// loadMotion's rotation vectors are relative to the take's mean orientation (rotation.h:
// log(mean^-1 * q)) for BVH and markers, so a still head is the zero vector and the three
// components are rotations about the head's own mean x, y, z axes; a rotation CSV's are kept.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/frame_mask.h"
#include "headmotion/frame_rate.h"

namespace headmotion {

// Audio and motion durations further apart than this are reported as a mismatch.
constexpr double kDurationTolerance = 0.1;
// Longest take accepted anywhere (48 hours): larger declared sizes are rejected before allocating.
constexpr double kMaxTakeSeconds = 48.0 * 3600.0;

// time holds frames() entries; valid, speaking and take hold frames() entries, or none where a
// track made in memory lacks the column (then read as all 1, all 1, all 0). The has-flags say
// which optional columns a file had and writeMotionCsv writes.
struct MotionTrack {
    std::vector<double> time;    // seconds in the take's audio; increasing within a take
    Eigen::Matrix3Xd rotvec;     // 3 x frames, radians (0 where not valid)
    FrameMask valid;             // 1 = measured, 0 = no measurement (e.g. a long marker gap)
    FrameMask speaking;          // 1 = the target speaker speaks (all 1 without the column)
    std::vector<int> take;       // the take index of each frame (all 0 without the column)
    bool hasValid = false, hasSpeaking = false, hasTake = false;
    double rate = 0;             // frames per second of a grid track; 0 = rows as read
    std::string source;          // file (and joint) it came from, for messages and exports
    // Seconds of a grid track (frames / rate); 0 for rows as read.
    double duration() const { return rate > 0 ? double(rotvec.cols()) / rate : 0.0; }
    Eigen::Index frames() const { return rotvec.cols(); }
    Eigen::Index validFrames() const;
};

// A grid track of `rotvec` at `rate` from `startSeconds`: every frame valid (hasValid, as
// `headmotion motion` writes it), speaking, take 0.
MotionTrack gridTrack(Eigen::Matrix3Xd rotvec, double rate, double startSeconds, std::string source);
// A predicted take as `predict` writes it: frame i at i / 100 s, speaking from `speaking` (0 past
// its end), take 0, no valid column.
MotionTrack predictedTrack(Eigen::Matrix3Xd rotvec, const std::vector<uint8_t>& speaking);

// The first `frames` frames (all of them if there are fewer), every column with them.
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

// Orientations sampled at `sourceRate` as a grid track at `rate` from time 0: slerp-resampled
// (rotation.h resampleSlerp), as rotation vectors relative to the sequence's mean orientation;
// every frame valid. What every reader of orientations (BVH, .npz, .npy, glTF) ends with.
// InputError naming `file` for a rate that is not positive, a take over kMaxTakeSeconds, or a
// source too coarse to resample.
MotionTrack orientationTrack(const std::vector<Eigen::Quaterniond>& orientations, double sourceRate, double rate,
                             const std::string& file, std::string source);

// Loads head motion from any supported file, picking the reader by content (a zip, NumPy's
// magic, glTF's, a BVH's HIERARCHY), else by extension, else a CSV:
//   BVH (.bvh)                  -> readBvh + headMotion(joint, relativeTo, rate); joint "" = the
//                                  head found by name (bvh.h findHeadJoint), else exact
//   SMPL-family .npz (BEAT2)    -> the head's orientation through the kinematic chain of
//                                  `poses` (docs/conventions.md); joint "" = head, or "neck", ...
//   .npy of rotation vectors    -> T x 3 axis-angle per frame at the rate given as "<file>@<fps>"
//   glTF (.gltf, .glb)          -> the rotation channel of the head node (our export's clip)
//   CSV with rx, ry, rz columns -> onFrameGrid(readMotionCsv(path, Takes::one), rate)
//                                  (joint/relativeTo must be default; speaking is not kept)
//   other CSV                   -> readMarkerCsv(rate)  (time + x,y,z per marker)
// A "<file>@<fps>" suffix (a number after the last '@') gives a source rate where the file has
// none (.npy; an .npz without mocap_frame_rate); elsewhere it is refused. All but the rotation
// CSV are relative to the take's mean orientation. InputError naming the file and the place
// for anything it cannot read; UsageError if joint/relativeTo are given for a format without
// joints. When `notes` is given it receives one line per thing the user should know (marker
// gaps left uninterpolated, masked frames), for the CLI to print.
MotionTrack loadMotion(const std::string& path, const std::string& joint = "",
                       const std::string& relativeTo = "", double rate = kFrameRate,
                       std::vector<std::string>* notes = nullptr);

// A motion file's length and source rate, from its header where the format has one (BVH:
// Frames and Frame Time; a BEAT2 .npz: the rows of `poses` at `mocap_frame_rate`), else read
// whole by loadMotion (the rate is then the track's, 100 Hz). Errors as loadMotion's.
struct MotionExtent {
    double seconds = 0, rate = 0;
};
MotionExtent motionExtent(const std::string& path);

// A motion file as a track to show or score: our head-motion CSV as its rows (readMotionCsv,
// possibly several takes, speaking and take kept), any other format through loadMotion.
MotionTrack readMotionTrack(const std::string& path);

}  // namespace headmotion
