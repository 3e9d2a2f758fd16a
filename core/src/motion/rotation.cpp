#include "headmotion/rotation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace headmotion {

Eigen::Quaterniond quatFromRotvec(const Eigen::Vector3d& rotvec) {
    const double angle = rotvec.norm();
    const double half = 0.5 * angle;
    // sin(half)/angle, by its series near 0 so tiny rotations keep full precision.
    const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
    Eigen::Quaterniond q;
    q.w() = std::cos(half);
    q.vec() = k * rotvec;
    return q;
}

Eigen::Vector3d rotvecFromQuat(const Eigen::Quaterniond& qIn) {
    Eigen::Quaterniond q = qIn;
    const double n = q.norm();
    if (!(n > 0) || !std::isfinite(n)) return Eigen::Vector3d::Zero();
    q.coeffs() /= n;
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const double s = q.vec().norm();
    if (s < 1e-12) return 2.0 * q.vec() / q.w();  // angle ~ 2 s / w, to rounding
    const double angle = 2.0 * std::atan2(s, q.w());
    return q.vec() * (angle / s);
}

Eigen::Matrix3d matrixFromRotvec(const Eigen::Vector3d& rotvec) {
    return quatFromRotvec(rotvec).toRotationMatrix();
}

Eigen::Quaterniond quatFromMatrix(const Eigen::Matrix3d& rotation) {
    Eigen::Quaterniond q(rotation);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return q;
}

Eigen::Vector3d rotvecFromMatrix(const Eigen::Matrix3d& rotation) {
    return rotvecFromQuat(quatFromMatrix(rotation));
}

double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return rotvecFromQuat(a.conjugate() * b).norm();
}

EulerOrder eulerOrder(const std::string& name) {
    if (name.size() != 3) throw std::invalid_argument("Euler order must be three axes like ZYX, got '" + name + "'");
    EulerOrder order;
    for (int i = 0; i < 3; ++i) {
        const char c = char(std::toupper(static_cast<unsigned char>(name[i])));
        if (c < 'X' || c > 'Z') throw std::invalid_argument("Euler order must use X, Y, Z, got '" + name + "'");
        order.axes[i] = c - 'X';
    }
    if (order.axes[0] == order.axes[1] || order.axes[1] == order.axes[2] || order.axes[0] == order.axes[2])
        throw std::invalid_argument("Euler order must use three different axes, got '" + name + "'");
    return order;
}

std::string eulerOrderName(const EulerOrder& order) {
    std::string s;
    for (int a : order.axes) s += char('X' + a);
    return s;
}

Eigen::Matrix3d axisRotation(int axis, double angle) {
    return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

Eigen::Matrix3d matrixFromEuler(const Eigen::Vector3d& angles, const EulerOrder& order) {
    return axisRotation(order.axes[0], angles[0]) * axisRotation(order.axes[1], angles[1]) *
           axisRotation(order.axes[2], angles[2]);
}

Eigen::Vector3d eulerFromMatrix(const Eigen::Matrix3d& R, const EulerOrder& order) {
    const int i = order.axes[0], j = order.axes[1], k = order.axes[2];
    // +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others.
    const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    const double sinB = s * R(i, k);
    const double cosB = std::hypot(R(i, i), R(i, j));
    const double b = std::atan2(sinB, cosB);
    double a, c;
    if (cosB > 1e-12) {
        a = std::atan2(-s * R(j, k), R(k, k));
        c = std::atan2(-s * R(i, j), R(i, i));
    } else {
        c = 0.0;  // gimbal lock: only a +/- c is defined
        a = std::atan2(s * R(k, j), R(j, j));
    }
    return {a, b, c};
}

Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& bIn, double t) {
    Eigen::Quaterniond b = bIn;
    if (a.coeffs().dot(b.coeffs()) < 0) b.coeffs() = -b.coeffs();
    // a * exp(t * log(a^-1 b)): exact on a constant angular velocity, and precise for small steps.
    const Eigen::Vector3d step = rotvecFromQuat(a.conjugate() * b);
    Eigen::Quaterniond q = a * quatFromRotvec(t * step);
    q.normalize();
    return q;
}

void makeHemisphereContinuous(std::vector<Eigen::Quaterniond>& sequence) {
    for (std::size_t i = 1; i < sequence.size(); ++i)
        if (sequence[i - 1].coeffs().dot(sequence[i].coeffs()) < 0) sequence[i].coeffs() = -sequence[i].coeffs();
}

Eigen::Index resampledFrameCount(Eigen::Index frames, double rateIn, double rateOut) {
    if (frames <= 0 || !(rateIn > 0) || !(rateOut > 0)) return 0;
    // The small slack keeps exact ratios (30 -> 100 Hz, 2065 frames) from rounding down one frame.
    const double n = std::floor(double(frames) * rateOut / rateIn + 1e-6);
    return std::max<Eigen::Index>(1, Eigen::Index(n));
}

std::vector<Eigen::Quaterniond> resampleSlerp(const std::vector<Eigen::Quaterniond>& sequence, double rateIn,
                                              double rateOut) {
    std::vector<Eigen::Quaterniond> out;
    if (sequence.empty()) return out;
    const Eigen::Index n = resampledFrameCount(Eigen::Index(sequence.size()), rateIn, rateOut);
    out.reserve(std::size_t(n));
    const std::size_t last = sequence.size() - 1;
    for (Eigen::Index k = 0; k < n; ++k) {
        const double pos = double(k) * rateIn / rateOut;
        std::size_t i = std::size_t(std::floor(pos));
        if (i >= last) {
            out.push_back(sequence[last].normalized());
            continue;
        }
        const double t = pos - double(i);
        out.push_back(t == 0.0 ? sequence[i].normalized() : slerp(sequence[i], sequence[i + 1], t));
    }
    makeHemisphereContinuous(out);
    return out;
}

std::vector<Eigen::Quaterniond> resampleSlerpAt(const std::vector<double>& times,
                                                const std::vector<Eigen::Quaterniond>& sequence,
                                                const std::vector<double>& outTimes) {
    std::vector<Eigen::Quaterniond> out;
    if (sequence.empty() || times.size() != sequence.size()) return out;
    out.reserve(outTimes.size());
    std::size_t i = 0;
    for (double t : outTimes) {
        if (t <= times.front()) {
            out.push_back(sequence.front().normalized());
            continue;
        }
        if (t >= times.back()) {
            out.push_back(sequence.back().normalized());
            continue;
        }
        // outTimes are usually increasing: walk forward, but restart if they are not.
        if (times[i] > t) i = 0;
        while (i + 1 < times.size() && times[i + 1] <= t) ++i;
        const double span = times[i + 1] - times[i];
        const double u = span > 0 ? (t - times[i]) / span : 0.0;
        out.push_back(u == 0.0 ? sequence[i].normalized() : slerp(sequence[i], sequence[i + 1], u));
    }
    makeHemisphereContinuous(out);
    return out;
}

Eigen::Quaterniond meanOrientation(const std::vector<Eigen::Quaterniond>& sequence, const std::vector<uint8_t>& valid) {
    Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
    std::size_t used = 0;
    for (std::size_t i = 0; i < sequence.size(); ++i) {
        if (!valid.empty() && (i >= valid.size() || !valid[i])) continue;
        const Eigen::Vector4d c = sequence[i].normalized().coeffs();
        if (!c.allFinite()) continue;
        scatter.noalias() += c * c.transpose();
        ++used;
    }
    if (used == 0) return Eigen::Quaterniond::Identity();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(scatter);
    Eigen::Vector4d v = eig.eigenvectors().col(3);  // eigenvalues ascend
    Eigen::Quaterniond q;
    q.coeffs() = v.normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return q;
}

Eigen::Matrix3Xd relativeRotvecs(const std::vector<Eigen::Quaterniond>& sequence, const Eigen::Quaterniond& reference) {
    Eigen::Matrix3Xd out(3, Eigen::Index(sequence.size()));
    const Eigen::Quaterniond inv = reference.normalized().conjugate();
    for (std::size_t i = 0; i < sequence.size(); ++i) out.col(Eigen::Index(i)) = rotvecFromQuat(inv * sequence[i]);
    return out;
}

std::vector<Eigen::Quaterniond> quatsFromRotvecs(const Eigen::Matrix3Xd& rotvecs) {
    std::vector<Eigen::Quaterniond> out;
    out.reserve(std::size_t(rotvecs.cols()));
    for (Eigen::Index i = 0; i < rotvecs.cols(); ++i) out.push_back(quatFromRotvec(rotvecs.col(i)));
    return out;
}

Eigen::Matrix3Xd rotvecsFromQuats(const std::vector<Eigen::Quaterniond>& sequence) {
    Eigen::Matrix3Xd out(3, Eigen::Index(sequence.size()));
    for (std::size_t i = 0; i < sequence.size(); ++i) out.col(Eigen::Index(i)) = rotvecFromQuat(sequence[i]);
    return out;
}

}  // namespace headmotion
