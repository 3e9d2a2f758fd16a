// The head-motion CSV, the project's one track format (also .npy by extension): columns
// time,rx,ry,rz[,speaking][,take], found by name in any order, other columns ignored.
// time is seconds in the take's audio; rx, ry, rz are rotation vectors in radians (README
// "Conventions"); speaking is 1/0 (all 1 when the column is absent); take is the take index of
// an experiment (all 0 when absent). Rows of one take have increasing times; a new take's rows
// may start again at any time.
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
    FrameMask speaking;              // n
    std::vector<int> take;           // n
    bool hasSpeaking = false, hasTake = false;
    Eigen::Index rows() const { return rotvec.cols(); }
};

// Errors name the file and the place: a missing column (line 1), a non-finite value (line,
// field), time not increasing within a take (line), a take that is not an index (line, field),
// no rows.
MotionCsv readMotionCsv(const std::string& path);
// The same on text in memory; `name` stands for the file in messages (fuzzing, tests).
MotionCsv parseMotionCsv(const std::string& text, const std::string& name);
// Writes time,rx,ry,rz, then speaking and take when the track has them.
void writeMotionCsv(const std::string& path, const MotionCsv& track);

// The rows of one take (in order); empty when the take has none.
MotionCsv rowsOfTake(const MotionCsv& track, int take);
// The distinct takes in order of first appearance.
std::vector<int> takesOf(const MotionCsv& track);

}  // namespace headmotion
