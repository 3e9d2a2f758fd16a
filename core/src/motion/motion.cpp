#include "headmotion/motion.h"

#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/frame_rate.h"
#include "headmotion/markers.h"
#include "headmotion/motion_csv.h"
#include "headmotion/rotation.h"
#include "headmotion/table.h"
#include "formats.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace headmotion {

Eigen::Index MotionTrack::validFrames() const {
    if (valid.empty()) return frames();
    return Eigen::Index(std::count_if(valid.begin(), valid.end(), [](uint8_t v) { return v != 0; }));
}

MotionTrack gridTrack(Eigen::Matrix3Xd rotvec, double rate, double startSeconds, std::string source) {
    MotionTrack track;
    const Eigen::Index n = rotvec.cols();
    track.rate = rate;
    track.rotvec = std::move(rotvec);
    track.source = std::move(source);
    track.time.resize(std::size_t(n));
    for (Eigen::Index i = 0; i < n; ++i) track.time[std::size_t(i)] = startSeconds + double(i) / rate;
    track.valid.assign(std::size_t(n), 1);
    track.speaking.assign(std::size_t(n), 1);
    track.take.assign(std::size_t(n), 0);
    track.hasValid = true;
    return track;
}

MotionTrack predictedTrack(Eigen::Matrix3Xd rotvec, const std::vector<uint8_t>& speaking) {
    MotionTrack t;
    t.rotvec = std::move(rotvec);
    t.hasSpeaking = true;
    for (Eigen::Index i = 0; i < t.rotvec.cols(); ++i) {
        t.time.push_back(double(i) / kFrameRate);
        t.speaking.push_back(i < Eigen::Index(speaking.size()) && speaking[std::size_t(i)] ? 1 : 0);
    }
    t.take.assign(t.time.size(), 0);
    return t;
}

MotionTrack trimFrames(const MotionTrack& track, Eigen::Index frames) {
    const Eigen::Index n = std::clamp<Eigen::Index>(frames, 0, track.frames());
    MotionTrack out = track;
    out.rotvec = track.rotvec.leftCols(n);
    out.time.resize(std::size_t(n));
    for (std::vector<uint8_t>* mask : {&out.valid, &out.speaking})
        if (!mask->empty()) mask->resize(std::size_t(n));
    if (!out.take.empty()) out.take.resize(std::size_t(n));
    return out;
}

Alignment alignDurations(double audioSeconds, double motionSeconds) {
    Alignment a;
    a.audioSeconds = audioSeconds;
    a.motionSeconds = motionSeconds;
    a.commonSeconds = std::max(0.0, std::min(audioSeconds, motionSeconds));
    a.mismatchSeconds = std::abs(audioSeconds - motionSeconds);
    a.mismatchReported = a.mismatchSeconds > kDurationTolerance;
    return a;
}

std::string describe(const Alignment& a) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "audio %.2f s, motion %.2f s: using %.2f s%s", a.audioSeconds, a.motionSeconds,
                  a.commonSeconds, a.mismatchReported ? " (durations differ by more than 0.1 s)" : "");
    return buf;
}

MotionTrack orientationTrack(const std::vector<Eigen::Quaterniond>& q, double sourceRate, double rate,
                             const std::string& file, std::string source) {
    if (!(rate > 0) || !std::isfinite(rate)) failInput(file, "", "motion rate must be positive");
    if (!(sourceRate > 0) || !std::isfinite(sourceRate))
        failInput(file, "", "source rate must be positive, got " + std::to_string(sourceRate));
    const double seconds = double(q.size()) / sourceRate;
    if (seconds > kMaxTakeSeconds)
        failInput(file, "", std::to_string(q.size()) + " frames at " + std::to_string(sourceRate) +
                                " fps is longer than the 48 h a take may last");
    // A hostile rate must not allocate without bound.
    const double outFrames = seconds * rate;
    if (outFrames > kMaxTakeSeconds * kFrameRate)
        failInput(file, "", "take too long to resample to " + std::to_string(rate) + " Hz");
    if (outFrames > 1e5 && outFrames > 1000.0 * double(q.size()))
        failInput(file, "", "Frame Time " + std::to_string(1.0 / sourceRate) + " s is too coarse to resample to " +
                                std::to_string(rate) + " Hz");
    const std::vector<Eigen::Quaterniond> resampled = resampleSlerp(q, sourceRate, rate);
    return gridTrack(relativeRotvecs(resampled, meanOrientation(resampled)), rate, 0.0, std::move(source));
}

namespace {
bool isDefaultJoint(const std::string& joint) {
    std::string j;
    for (char c : joint) j += char(std::tolower(static_cast<unsigned char>(c)));
    return j.empty() || j == "head";
}
MotionTrack loadMotionCsv(const std::string& path, double rate, std::vector<std::string>* notes) {
    // Peek at the header to tell rotations from markers.
    const Table table = readCsv(path);
    if (isRotationTable(table)) return onFrameGrid(readMotionCsv(path, Takes::one), rate);
    MarkerMotion m = readMarkerMotion(path, rate);
    if (notes) {
        for (const MarkerGap& g : m.gaps)
            if (!g.interpolated) notes->push_back(path + ": " + describe(g));
        if (m.maskedRows > 0)
            notes->push_back(path + ": " + std::to_string(m.maskedRows) +
                             " rows have fewer than 3 markers and are masked (valid = 0)");
    }
    return std::move(m.track);
}
}  // namespace

MotionTrack loadMotion(const std::string& spec, const std::string& joint, const std::string& relativeTo, double rate,
                       std::vector<std::string>* notes) {
    const MotionFile file = motionFile(spec);
    const std::string& path = file.path;
    if (file.rate != 0 && file.format != MotionFormat::npy && file.format != MotionFormat::npz)
        throw UsageError(spec + ": a rate after '@' is for .npy and .npz files only; " + path + " has its own");
    MotionTrack track;
    switch (file.format) {
        case MotionFormat::bvh: return headMotion(readBvh(path), joint, relativeTo, rate);
        case MotionFormat::npz: return smplHeadMotion(path, joint, relativeTo, file.rate, rate);
        case MotionFormat::gltf: return gltfHeadMotion(path, joint, rate);
        case MotionFormat::npy:
        case MotionFormat::csv: break;
    }
    if (!isDefaultJoint(joint) || !relativeTo.empty())
        throw UsageError("--joint and --relative-to apply to BVH, .npz and glTF files only, not to " + path);
    if (file.format == MotionFormat::npy) return rotvecNpyMotion(path, file.rate, rate);
    track = loadMotionCsv(path, rate, notes);
    if (notes && track.validFrames() < track.frames())
        notes->push_back(path + ": " + std::to_string(track.frames() - track.validFrames()) + " of " +
                         std::to_string(track.frames()) + " frames masked");
    return track;
}

MotionTrack readMotionTrack(const std::string& spec) {
    const MotionFile file = motionFile(spec);
    if (file.format == MotionFormat::csv && file.rate == 0 && isRotationTable(readCsv(file.path)))
        return readMotionCsv(file.path);
    return loadMotion(spec);
}

MotionExtent motionExtent(const std::string& path) {
    const MotionFile f = motionFile(path);
    MotionExtent e;
    if (f.format == MotionFormat::bvh) {
        const BvhExtent b = readBvhExtent(f.path);
        return {double(b.frames) * b.frameTime, 1.0 / b.frameTime};
    }
    if (f.format == MotionFormat::npz && smplExtent(f.path, e.seconds, e.rate)) return e;
    const MotionTrack m = loadMotion(path);
    return {m.duration(), m.rate};
}

}  // namespace headmotion
