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
//   MotionCsv m = readMotionCsv("predictions/cccae_test.csv");  // InputError "<file>:line N, field F: ..."
//   MotionCsv one = rowsOfTake(m, 2);
//   writeMotionCsv("out.csv", m);                               // atomic, %.9g (float32 exact)
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "headmotion/frame_mask.h"

namespace headmotion {

struct MotionCsv {
    std::vector<double> time;        // seconds in the take
    Eigen::MatrixXd rotvec;          // 3 × n radians
    FrameMask valid;                 // n
    FrameMask speaking;              // n
    std::vector<int> take;           // n
    bool hasValid = false, hasSpeaking = false, hasTake = false;
    std::string source;              // the file(s) it came from, for messages
    Eigen::Index rows() const { return rotvec.cols(); }
};

// Errors name the file and the place: a missing column (line 1), a non-finite value in a valid
// row (line, field), time not increasing within a take (line), a take that is not an index or a
// flag that is not 0/1 (line, field), no rows.
MotionCsv readMotionCsv(const std::string& path);
// The same on text in memory; `name` stands for the file in messages (fuzzing, tests).
MotionCsv parseMotionCsv(const std::string& text, const std::string& name);
// Writes time,rx,ry,rz, then valid, speaking and take when the track has them.
void writeMotionCsv(const std::string& path, const MotionCsv& track);

// The given rows (indices in order), every column with them.
MotionCsv rowsAt(const MotionCsv& track, const std::vector<Eigen::Index>& rows);
// The rows of one take (in order); empty when the take has none.
MotionCsv rowsOfTake(const MotionCsv& track, int take);
// The distinct takes in order of first appearance.
std::vector<int> takesOf(const MotionCsv& track);

}  // namespace headmotion
