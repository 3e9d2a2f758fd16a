// Rotations in double precision: unit quaternions, rotation vectors (axis * angle, radians),
// 3x3 matrices, BVH Euler angles, slerp resampling and the mean orientation of a take.
//
//   Eigen::Quaterniond q = quatFromRotvec(r);           Eigen::Vector3d r = rotvecFromQuat(q);
//   Eigen::Matrix3d R = matrixFromEuler(a, eulerOrder("ZYX"));   // R = Rz(a0) * Ry(a1) * Rx(a2)
//   auto q100 = resampleSlerp(q30, 30.0, 100.0);       // continuous hemisphere, slerp
//   Eigen::Quaterniond m = meanOrientation(q100);       // chordal (eigenvector) mean
//   Eigen::Matrix3Xd rel = relativeRotvecs(q100, m);    // log(m^-1 * q), frames as columns
//
// Conventions: rotations act on column vectors (x' = R x). Euler angles follow BVH: the channel
// order lists the axes in the order the rotations are multiplied, R = R_c1 * R_c2 * R_c3
// (intrinsic). A "relative" rotation is expressed in the reference's own frame, ref^-1 * q.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace headmotion {

// ---- conversions ------------------------------------------------------------------------------
// Exact to rounding for all angles (atan2-based, with series near zero).
Eigen::Quaterniond quatFromRotvec(const Eigen::Vector3d& rotvec);
// The rotation vector with angle in [0, pi] (q and -q give the same).
Eigen::Vector3d rotvecFromQuat(const Eigen::Quaterniond& q);
Eigen::Matrix3d matrixFromRotvec(const Eigen::Vector3d& rotvec);
Eigen::Vector3d rotvecFromMatrix(const Eigen::Matrix3d& rotation);
// Nearest rotation for a (nearly) orthonormal matrix.
Eigen::Quaterniond quatFromMatrix(const Eigen::Matrix3d& rotation);
// Geodesic angle between two orientations, radians in [0, pi].
double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// ---- Euler angles in BVH channel order ---------------------------------------------------------
// axes[i] is 0 (X), 1 (Y) or 2 (Z); the three are distinct (Tait-Bryan).
struct EulerOrder {
    std::array<int, 3> axes{2, 1, 0};
    bool operator==(const EulerOrder&) const = default;
};
// "XYZ", "zyx", ...; throws std::invalid_argument for anything else.
EulerOrder eulerOrder(const std::string& name);
std::string eulerOrderName(const EulerOrder& order);
// The six orders, for tests and menus.
inline constexpr std::array<const char*, 6> kEulerOrderNames = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

// Rotation by `angle` radians about one coordinate axis (0, 1, 2).
Eigen::Matrix3d axisRotation(int axis, double angle);
// R = R_axes[0](angles[0]) * R_axes[1](angles[1]) * R_axes[2](angles[2]).
Eigen::Matrix3d matrixFromEuler(const Eigen::Vector3d& angles, const EulerOrder& order);
// The inverse: angles (radians, in channel order) with the middle angle in [-pi/2, pi/2].
// At gimbal lock the last angle is set to 0.
Eigen::Vector3d eulerFromMatrix(const Eigen::Matrix3d& rotation, const EulerOrder& order);

// ---- sequences --------------------------------------------------------------------------------
// Shortest-path spherical interpolation, t in [0, 1]; accurate for tiny angles.
Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);

// Flips signs so consecutive quaternions lie in the same hemisphere (dot >= 0).
void makeHemisphereContinuous(std::vector<Eigen::Quaterniond>& sequence);

// Frames of a take of `frames` frames at rateIn once resampled to rateOut: the take lasts
// frames / rateIn seconds, and the output has floor(duration * rateOut) frames (at least 1).
// 2065 frames at 30 fps (68.83 s) -> 6883 frames at 100 Hz.
Eigen::Index resampledFrameCount(Eigen::Index frames, double rateIn, double rateOut);

// Output frame k is at time k / rateOut, i.e. source position k * rateIn / rateOut; it is the
// slerp between the two source frames around it. Past the last source frame the last one is
// held. The result is hemisphere-continuous. Empty in, empty out.
std::vector<Eigen::Quaterniond> resampleSlerp(const std::vector<Eigen::Quaterniond>& sequence,
                                              double rateIn, double rateOut);

// The same on time stamps: times strictly increasing, one per quaternion; output at outTimes
// (held constant outside [times.front(), times.back()]).
std::vector<Eigen::Quaterniond> resampleSlerpAt(const std::vector<double>& times,
                                                const std::vector<Eigen::Quaterniond>& sequence,
                                                const std::vector<double>& outTimes);

// Chordal L2 mean: the unit eigenvector of sum(q q^T) with the largest eigenvalue (sign-free,
// so hemisphere flips do not matter). Frames with valid[i] == 0 are left out when `valid` is
// given (same length as the sequence). Identity if nothing is left.
Eigen::Quaterniond meanOrientation(const std::vector<Eigen::Quaterniond>& sequence,
                                   const std::vector<uint8_t>& valid = {});

// Column i = rotvecFromQuat(reference^-1 * sequence[i]).
Eigen::Matrix3Xd relativeRotvecs(const std::vector<Eigen::Quaterniond>& sequence,
                                 const Eigen::Quaterniond& reference);

// Column-wise conversions between rotation vectors (3 x frames) and quaternions.
std::vector<Eigen::Quaterniond> quatsFromRotvecs(const Eigen::Matrix3Xd& rotvecs);
Eigen::Matrix3Xd rotvecsFromQuats(const std::vector<Eigen::Quaterniond>& sequence);

}  // namespace headmotion
