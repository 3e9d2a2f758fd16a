// Head motion from CSV files onto the frame grid: rotation vectors (time,rx,ry,rz) or raw 3-D
// marker positions.
//
//   MotionTrack r = onFrameGrid(readMotionCsv("rot.csv", Takes::one));  // resampled to 100 Hz if needed
//   MarkerMotion m = readMarkerMotion("markers.csv");     // rigid-body rotation per frame
//   for (const MarkerGap& g : m.gaps) if (!g.interpolated) puts(describe(g).c_str());
//   MotionTrack head = m.track;                           // same as readMarkerCsv(path)
//
// Rotation rows (one take's head-motion CSV as readMotionCsv reads it, motion_csv.h): if the
// time steps are not already 1/rate the rotations of the valid rows are resampled by slerp
// onto a grid t0 + k/rate; output frames inside a time jump longer than 100 ms (or 1.5 median
// steps), or next to a row without a measurement, are masked. Values are kept as given (not
// re-centred), exactly so when the rows are already on the grid. speaking is not resampled.
//
// Marker CSV: first column time (seconds, increasing), then x,y,z of each of 3 or more markers
// rigidly attached to the head (any unit). A marker is missing in a row when any of its three
// coordinates is NaN/empty. Missing runs of at most 100 ms with a sample on both sides are
// filled by linear interpolation per coordinate; longer runs stay missing, and a row with fewer
// than 3 markers left is masked. The rotation of each row is the least-squares rigid rotation
// (Kabsch / Soederkvist & Wedin SVD with the reflection fix) taking the centred reference onto
// the row's centred markers, where the reference is the per-marker mean of the complete rows
// refined by generalised Procrustes (each row aligned to the mean shape, then re-averaged).
// Rotations are resampled by slerp to `rate` and returned relative to their mean orientation,
// as headMotion() does for BVH.
#pragma once
#include "headmotion/motion.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace headmotion {

struct Table;

// Gaps longer than this are masked instead of interpolated.
constexpr double kMaxInterpolatedGapSeconds = 0.100;

// One take's rows (times increasing; std::invalid_argument otherwise) on the grid of `rate`;
// InputError naming rows.source for a span over 48 hours or a time column gone wrong.
MotionTrack onFrameGrid(const MotionTrack& rows, double rate = kFrameRate);

// A run of rows where one marker is missing.
struct MarkerGap {
    int marker = 0;               // 0-based marker index (columns 2+3*marker .. 4+3*marker, 1-based)
    Eigen::Index firstRow = 0;    // 0-based data row
    Eigen::Index rows = 0;
    long firstLine = 0;           // line in the file of the first missing row
    double startSeconds = 0;      // time of the first missing row
    double endSeconds = 0;        // end of the gap: last missing row's time + one time step
    bool interpolated = false;    // filled (<= 100 ms) or left missing
};
// e.g. "marker 2: 0.350 s missing from 12.340 s (line 1236), masked"
std::string describe(const MarkerGap& gap);

struct MarkerMotion {
    MotionTrack track;
    std::vector<MarkerGap> gaps;   // every gap, interpolated or not, in order of marker then time
    int markers = 0;
    double inputRate = 0;          // 1 / median time step of the file
    Eigen::Index maskedRows = 0;   // input rows left with fewer than 3 markers
    Eigen::Matrix3Xd reference;    // centred reference shape (3 x markers)
};

MarkerMotion readMarkerMotion(const std::string& path, double rate = kFrameRate);
MarkerMotion parseMarkerMotion(const std::string& text, const std::string& name, double rate = kFrameRate);
MotionTrack readMarkerCsv(const std::string& path, double rate = kFrameRate);

// The least-squares rotation R minimising sum |R * from_i - to_i|^2 over the columns of two
// centred point sets (3 x n each), always a proper rotation (det +1).
Eigen::Matrix3d kabschRotation(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to);

// True when a CSV header (from readCsv/parseCsv) has rx, ry and rz columns (motionColumn).
bool isRotationTable(const Table& table);

}  // namespace headmotion
