// The head-motion CSV, the project's one track format (also .npy by extension), written by every
// command through writeMotionCsv: columns time,rx,ry,rz[,valid][,speaking][,take], found by
// name in any order, other columns ignored (docs/conventions.md "Head-motion CSV").
//   time      seconds in the take's audio; increasing within a take, a new take may start again
//   rx,ry,rz  the rotation vector, radians (README "Conventions")
//   valid     1 = measured, 0 = no measurement (e.g. a long marker gap; rx..rz may be NaN or
//             empty and read as 0): scorers leave the frame out, renderers interpolate across
//             it. All 1 when absent.
//   speaking  1 = the target speaker speaks (the frames an experiment trains and scores on),
//             0 = not. All 1 when absent.
//   take      the take index of an experiment's rows. All 0 when absent.
// `headmotion motion` writes valid; an experiment's predictions write speaking and take; each
// reads the other's files, with these meanings.
//
// The reader keeps the rows as they are (a MotionTrack of rate 0, motion.h); onFrameGrid
// (markers.h) puts one take's rows on the frame grid, as loadMotion does.
//
//   MotionTrack m = readMotionCsv("predictions/cccae_test.csv");  // InputError "<file>:line N, field F: ..."
//   MotionTrack one = rowsOfTake(m, 2);
//   writeMotionCsv("out.csv", m);                                 // atomic, %.9g (float32 exact)
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "headmotion/motion.h"

namespace headmotion {

struct Table;

// Rows of any takes, or of one take only (a file of several is refused at the first row of
// another take: "holds rows of several takes; give one take's motion").
enum class Takes { any, one };

// Errors name the file and the place: a missing column (line 1), a non-finite value in a valid
// row (line, field), time not increasing within a take (line), a take that is not an index or a
// flag that is not 0/1 (line, field), no rows.
MotionTrack readMotionCsv(const std::string& path, Takes takes = Takes::any);
// The same on text in memory; `name` stands for the file in messages (fuzzing, tests).
MotionTrack parseMotionCsv(const std::string& text, const std::string& name, Takes takes = Takes::any);
// Writes time,rx,ry,rz, then valid, speaking and take when the track has them.
void writeMotionCsv(const std::string& path, const MotionTrack& track);

// The index of a motion file's column `name` (lower case; the header's case, spaces and quotes
// are ignored), -1 when it has none.
long motionColumn(const Table& table, const std::string& name);

// The given rows (indices in order), every column with them; rows as read (rate 0).
MotionTrack rowsAt(const MotionTrack& track, const std::vector<Eigen::Index>& rows);
// The rows of one take (in order); empty when the take has none.
MotionTrack rowsOfTake(const MotionTrack& track, int take);
// The distinct takes in order of first appearance.
std::vector<int> takesOf(const MotionTrack& track);

}  // namespace headmotion
