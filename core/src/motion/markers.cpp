#include "headmotion/markers.h"

#include "headmotion/error.h"
#include "headmotion/motion_csv.h"
#include "headmotion/rotation.h"
#include "headmotion/table.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace headmotion {

namespace {


std::string headerList(const Table& table) {
    std::string s;
    for (std::size_t i = 0; i < table.columns.size() && i < 8; ++i) s += (i ? "," : "") + table.columns[i];
    if (table.columns.size() > 8) s += ",...";
    return s;
}

std::string number(double v, int decimals = 3) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// The median of the steps between increasing times; 0 for fewer than two.
double medianStepOf(const std::vector<double>& times) {
    if (times.size() < 2) return 0;
    std::vector<double> steps(times.size() - 1);
    for (std::size_t i = 1; i < times.size(); ++i) steps[i - 1] = times[i] - times[i - 1];
    std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
    return steps[steps.size() / 2];
}

// Checks the time column (finite, strictly increasing) and returns it with the median step.
std::vector<double> checkedTimes(const Table& table, int column, const std::string& name,
                                 const std::vector<long>& lines, double& medianStep) {
    const Eigen::Index rows = table.rows.rows();
    std::vector<double> times(static_cast<std::size_t>(rows));
    for (Eigen::Index r = 0; r < rows; ++r) {
        const double t = table.rows(r, column);
        if (!std::isfinite(t))
            failInput(name, atField(lines[std::size_t(r)], column + 1), "time is " + std::string(std::isnan(t) ? "NaN" : "infinite"));
        if (r > 0 && !(t > times[std::size_t(r - 1)]))
            failInput(name, atField(lines[std::size_t(r)], column + 1),
                      "time " + number(t, 6) + " does not increase (previous row " + number(times[std::size_t(r - 1)], 6) + ")");
        times[std::size_t(r)] = t;
    }
    medianStep = medianStepOf(times);
    return times;
}

// Resamples per-row orientations onto t0 + k/rate. `usable` rows carry a rotation; others
// are skipped by the interpolation and mask the output frames around them, as do time jumps
// longer than maxJump.
MotionTrack resampleRows(const std::vector<double>& times, const std::vector<Eigen::Quaterniond>& rowQuats,
                         const std::vector<uint8_t>& usable, double medianStep, double rate, double maxJump,
                         const std::string& name) {
    if (!(rate > 0) || !std::isfinite(rate)) failInput(name, "", "motion rate must be positive");
    const std::size_t rows = times.size();
    const double step = rows > 1 ? medianStep : 1.0 / rate;
    const double span = times.back() - times.front() + step;
    if (span > kMaxTakeSeconds || span * rate > kMaxTakeSeconds * kFrameRate)
        failInput(name, "", "time column spans " + number(span, 1) + " s, more than 48 hours at " + number(rate, 0) + " Hz");
    const Eigen::Index n = std::max<Eigen::Index>(1, Eigen::Index(std::floor(span * rate + 1e-6)));
    // Upsampling by more than 1000x is not a motion file but a time column gone wrong.
    if (n > 100000 && double(n) > 1000.0 * double(rows))
        failInput(name, "", "time column spans " + number(span, 1) + " s for only " + std::to_string(rows) + " rows");

    std::vector<Eigen::Quaterniond> out;
    FrameMask valid(std::size_t(n), 0);

    bool steady = Eigen::Index(rows) == n;
    for (std::size_t i = 1; i < rows && steady; ++i)
        steady = std::abs((times[i] - times[i - 1]) * rate - 1.0) < 1e-6;
    if (steady) {
        // Already on the grid: copy, so a file at the target rate comes back unchanged.
        out = rowQuats;
        for (std::size_t i = 0; i < rows; ++i) valid[i] = usable[i];
    } else {
        std::vector<double> tu;
        std::vector<Eigen::Quaterniond> qu;
        for (std::size_t i = 0; i < rows; ++i)
            if (usable[i]) {
                tu.push_back(times[i]);
                qu.push_back(rowQuats[i]);
            }
        std::vector<double> outTimes(static_cast<std::size_t>(n));
        for (Eigen::Index k = 0; k < n; ++k) outTimes[std::size_t(k)] = times.front() + double(k) / rate;
        if (qu.empty()) {
            out.assign(std::size_t(n), Eigen::Quaterniond::Identity());
        } else {
            out = resampleSlerpAt(tu, qu, outTimes);
        }
        std::size_t i = 0;
        for (Eigen::Index k = 0; k < n; ++k) {
            const double t = outTimes[std::size_t(k)];
            while (i + 1 < rows && times[i + 1] <= t + 1e-9) ++i;
            bool ok;
            if (std::abs(t - times[i]) <= 1e-9) ok = usable[i];
            else if (i + 1 < rows) ok = usable[i] && usable[i + 1] && times[i + 1] - times[i] <= maxJump;
            else ok = usable[i] && t - times[i] <= step + 1e-9;
            valid[std::size_t(k)] = ok;
        }
    }
    makeHemisphereContinuous(out);
    MotionTrack track = gridTrack(rotvecsFromQuats(out), rate, times.front(), name);
    track.valid = std::move(valid);
    return track;
}

}  // namespace

bool isRotationTable(const Table& table) {
    return motionColumn(table, "rx") >= 0 && motionColumn(table, "ry") >= 0 && motionColumn(table, "rz") >= 0;
}

MotionTrack onFrameGrid(const MotionTrack& rows, double rate) {
    const Eigen::Index n = rows.frames();
    if (n == 0) failInput(rows.source, "", "no rows after the header");
    for (Eigen::Index r = 1; r < n; ++r)
        if ((!rows.take.empty() && rows.take[std::size_t(r)] != rows.take[0]) || !(rows.time[std::size_t(r)] > rows.time[std::size_t(r - 1)]))
            throw std::invalid_argument("onFrameGrid: " + rows.source + " is not one take's rows in increasing time");
    const double medianStep = medianStepOf(rows.time);
    const FrameMask usable = rows.valid.empty() ? FrameMask(std::size_t(n), 1) : rows.valid;
    std::vector<Eigen::Quaterniond> q(std::size_t(n), Eigen::Quaterniond::Identity());
    for (Eigen::Index r = 0; r < n; ++r)
        if (usable[std::size_t(r)]) q[std::size_t(r)] = quatFromRotvec(rows.rotvec.col(r));
    const double maxJump = std::max(kMaxInterpolatedGapSeconds, 1.5 * medianStep) + 1e-9;
    MotionTrack track = resampleRows(rows.time, q, usable, medianStep, rate, maxJump, rows.source);
    // Rows already on the grid keep their values exactly.
    bool copied = track.frames() == n;
    for (Eigen::Index r = 1; r < n && copied; ++r)
        copied = std::abs((rows.time[std::size_t(r)] - rows.time[std::size_t(r - 1)]) * rate - 1.0) < 1e-6;
    if (copied)
        for (Eigen::Index r = 0; r < n; ++r) {
            if (usable[std::size_t(r)]) track.rotvec.col(r) = rows.rotvec.col(r);
            else track.rotvec.col(r).setZero();
        }
    return track;
}

Eigen::Matrix3d kabschRotation(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
    const Eigen::Matrix3d h = to * from.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    // Reflection fix: flip the weakest axis when U V^T would be a reflection.
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

std::string describe(const MarkerGap& gap) {
    const double length = gap.endSeconds - gap.startSeconds;
    return "marker " + std::to_string(gap.marker + 1) + ": " + std::to_string(gap.rows) + " rows (" +
           number(length, 3) + " s) missing from " + number(gap.startSeconds, 3) + " s (line " +
           std::to_string(gap.firstLine) + "), " + (gap.interpolated ? "interpolated" : "not interpolated");
}

namespace {

// The marker count of a marker CSV's header: time first, then x,y,z per marker, at least 3.
int checkMarkerColumns(const Table& table, const std::string& name) {
    const int cols = int(table.columns.size());
    int ct = motionColumn(table, "time");
    if (ct < 0) ct = 0;
    if (ct != 0) failInput(name, atLine(1), "the first column of a marker CSV must be time (header: " + headerList(table) + ")");
    const int coords = cols - 1;
    if (coords % 3 != 0)
        failInput(name, atLine(1), std::to_string(coords) + " columns after time is not x,y,z per marker (not a multiple of 3)");
    const int markers = coords / 3;
    if (markers < 3)
        failInput(name, atLine(1), "only " + std::to_string(markers) + " marker(s) (" + std::to_string(coords) +
                                       " columns after time); a head rotation needs at least 3 markers");
    if (table.rows.rows() == 0) failInput(name, "", "no data rows after the header");
    return markers;
}

// Each marker's positions over the rows, and which rows hold it (after gap filling).
struct MarkerPositions {
    std::vector<Eigen::Matrix3Xd> positions;                       // positions[m] is 3 x rows
    Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic> present;  // markers x rows

    // The markers' positions at row r, 3 x markers.
    Eigen::Matrix3Xd frame(Eigen::Index r) const {
        Eigen::Matrix3Xd x(3, Eigen::Index(positions.size()));
        for (std::size_t m = 0; m < positions.size(); ++m) x.col(Eigen::Index(m)) = positions[m].col(r);
        return x;
    }
};

MarkerPositions readPositions(const Table& table, int markers) {
    const Eigen::Index rows = table.rows.rows();
    MarkerPositions p{std::vector<Eigen::Matrix3Xd>(std::size_t(markers), Eigen::Matrix3Xd(3, rows)),
                      Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic>(markers, rows)};
    for (int m = 0; m < markers; ++m)
        for (Eigen::Index r = 0; r < rows; ++r) {
            const Eigen::Vector3d x = table.rows.block<1, 3>(r, 1 + 3 * m).transpose();
            p.positions[std::size_t(m)].col(r) = x;
            p.present(m, r) = x.allFinite();
        }
    return p;
}

// Finds every run of rows a marker is missing from; bounded runs up to
// kMaxInterpolatedGapSeconds are filled linearly and marked present.
std::vector<MarkerGap> fillGaps(MarkerPositions& p, const std::vector<double>& times, const std::vector<long>& lines,
                                double step) {
    std::vector<MarkerGap> gaps;
    const Eigen::Index rows = p.present.cols();
    for (int m = 0; m < int(p.positions.size()); ++m) {
        Eigen::Matrix3Xd& positions = p.positions[std::size_t(m)];
        Eigen::Index r = 0;
        while (r < rows) {
            if (p.present(m, r)) {
                ++r;
                continue;
            }
            Eigen::Index e = r;
            while (e < rows && !p.present(m, e)) ++e;  // [r, e) missing
            MarkerGap gap;
            gap.marker = m;
            gap.firstRow = r;
            gap.rows = e - r;
            gap.firstLine = lines[std::size_t(r)];
            gap.startSeconds = times[std::size_t(r)];
            gap.endSeconds = times[std::size_t(e - 1)] + step;
            const bool bounded = r > 0 && e < rows;
            if (bounded && gap.endSeconds - gap.startSeconds <= kMaxInterpolatedGapSeconds + 1e-9) {
                const double t0 = times[std::size_t(r - 1)], t1 = times[std::size_t(e)];
                const Eigen::Vector3d p0 = positions.col(r - 1), p1 = positions.col(e);
                for (Eigen::Index k = r; k < e; ++k) {
                    const double u = (times[std::size_t(k)] - t0) / (t1 - t0);
                    positions.col(k) = (1 - u) * p0 + u * p1;
                    p.present(m, k) = 1;
                }
                gap.interpolated = true;
            }
            gaps.push_back(gap);
            r = e;
        }
    }
    return gaps;
}

Eigen::Matrix3Xd centred(Eigen::Matrix3Xd x) {
    x.colwise() -= x.rowwise().mean();
    return x;
}

// The markers' rigid shape: the mean of the complete rows, refined by generalised Procrustes.
// Refuses a take without a complete row or whose shape is (nearly) collinear.
Eigen::Matrix3Xd referenceShape(const MarkerPositions& p, const std::string& name) {
    const int markers = int(p.positions.size());
    std::vector<Eigen::Index> complete;
    for (Eigen::Index r = 0; r < p.present.cols(); ++r)
        if (p.present.col(r).cast<int>().sum() == markers) complete.push_back(r);
    if (complete.empty())
        failInput(name, "", "no row has all " + std::to_string(markers) + " markers, so there is no reference shape");
    Eigen::Matrix3Xd reference = Eigen::Matrix3Xd::Zero(3, markers);
    for (Eigen::Index r : complete) reference += centred(p.frame(r));
    reference /= double(complete.size());
    for (int iteration = 0; iteration < 3; ++iteration) {
        Eigen::Matrix3Xd next = Eigen::Matrix3Xd::Zero(3, markers);
        for (Eigen::Index r : complete) {
            const Eigen::Matrix3Xd x = centred(p.frame(r));
            next += kabschRotation(reference, x).transpose() * x;
        }
        reference = centred(next / double(complete.size()));
    }
    Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(reference);
    const Eigen::Vector3d s = svd.singularValues();
    if (!(s[1] > 1e-9 * s[0])) failInput(name, "", "the markers are (nearly) collinear, their rotation is not defined");
    return reference;
}

// Each row's rotation from the reference to the markers present in it; a row with fewer than
// 3 markers, or only collinear ones, is not usable and counts in maskedRows.
struct RowRotations {
    std::vector<Eigen::Quaterniond> quats;
    std::vector<uint8_t> usable;
    Eigen::Index maskedRows = 0;
};

RowRotations rowRotations(const MarkerPositions& p, const Eigen::Matrix3Xd& reference) {
    const Eigen::Index rows = p.present.cols();
    const int markers = int(p.positions.size());
    RowRotations out{std::vector<Eigen::Quaterniond>(std::size_t(rows), Eigen::Quaterniond::Identity()),
                     std::vector<uint8_t>(std::size_t(rows), 0), 0};
    std::vector<int> subset;
    for (Eigen::Index r = 0; r < rows; ++r) {
        subset.clear();
        for (int m = 0; m < markers; ++m)
            if (p.present(m, r)) subset.push_back(m);
        if (int(subset.size()) < 3) {
            ++out.maskedRows;
            continue;
        }
        Eigen::Matrix3Xd a(3, subset.size()), b(3, subset.size());
        for (std::size_t k = 0; k < subset.size(); ++k) {
            a.col(Eigen::Index(k)) = reference.col(subset[k]);
            b.col(Eigen::Index(k)) = p.positions[std::size_t(subset[k])].col(r);
        }
        a = centred(a);
        b = centred(b);
        Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(a);
        if (!(svd.singularValues()[1] > 1e-6 * svd.singularValues()[0])) {
            ++out.maskedRows;  // the markers left are collinear
            continue;
        }
        out.quats[std::size_t(r)] = quatFromMatrix(kabschRotation(a, b));
        out.usable[std::size_t(r)] = 1;
    }
    return out;
}

}  // namespace

MarkerMotion parseMarkerMotion(const std::string& text, const std::string& name, double rate) {
    const Table table = parseCsv(text, name);
    const Eigen::Index rows = table.rows.rows();
    MarkerMotion result;
    result.markers = checkMarkerColumns(table, name);
    double medianStep = 0;
    const std::vector<double> times = checkedTimes(table, 0, name, table.lines, medianStep);
    const double step = rows > 1 ? medianStep : 1.0 / rate;
    result.inputRate = rows > 1 ? 1.0 / medianStep : 0.0;

    MarkerPositions positions = readPositions(table, result.markers);
    result.gaps = fillGaps(positions, times, table.lines, step);
    result.reference = referenceShape(positions, name);
    const RowRotations rotations = rowRotations(positions, result.reference);
    result.maskedRows = rotations.maskedRows;

    const double maxJump = std::max(kMaxInterpolatedGapSeconds, 1.5 * step) + 1e-9;
    MotionTrack raw = resampleRows(times, rotations.quats, rotations.usable, step, rate, maxJump, name);
    // Relative to the take's mean orientation, as for BVH.
    std::vector<Eigen::Quaterniond> q = quatsFromRotvecs(raw.rotvec);
    raw.rotvec = relativeRotvecs(q, meanOrientation(q, raw.valid));
    for (Eigen::Index k = 0; k < raw.frames(); ++k)
        if (!raw.valid[std::size_t(k)]) raw.rotvec.col(k).setZero();
    result.track = std::move(raw);
    return result;
}

MarkerMotion readMarkerMotion(const std::string& path, double rate) { return parseMarkerMotion(readTextFile(path), path, rate); }

MotionTrack readMarkerCsv(const std::string& path, double rate) { return readMarkerMotion(path, rate).track; }

}  // namespace headmotion
