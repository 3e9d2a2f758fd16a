#include "headmotion/motion.h"

#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/markers.h"
#include "headmotion/motion_csv.h"
#include "headmotion/table.h"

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

namespace {
std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}
bool isDefaultJoint(const std::string& joint) {
    std::string j;
    for (char c : joint) j += char(std::tolower(static_cast<unsigned char>(c)));
    return j.empty() || j == "head";
}
}  // namespace

MotionTrack loadMotion(const std::string& path, const std::string& joint, const std::string& relativeTo, double rate,
                       std::vector<std::string>* notes) {
    if (lowerExtension(path) == ".bvh") return headMotion(readBvh(path), joint, relativeTo, rate);
    if (!isDefaultJoint(joint) || !relativeTo.empty())
        throw UsageError("--joint and --relative-to apply to BVH files only, not to " + path);
    // A CSV: peek at the header to tell rotations from markers.
    const Table table = readCsv(path);
    MotionTrack track;
    if (isRotationTable(table)) {
        track = onFrameGrid(readMotionCsv(path, Takes::one), rate);
    } else {
        MarkerMotion m = readMarkerMotion(path, rate);
        if (notes) {
            for (const MarkerGap& g : m.gaps)
                if (!g.interpolated) notes->push_back(path + ": " + describe(g));
            if (m.maskedRows > 0)
                notes->push_back(path + ": " + std::to_string(m.maskedRows) +
                                 " rows have fewer than 3 markers and are masked (valid = 0)");
        }
        track = std::move(m.track);
    }
    if (notes && track.validFrames() < track.frames())
        notes->push_back(path + ": " + std::to_string(track.frames() - track.validFrames()) + " of " +
                         std::to_string(track.frames()) + " frames masked");
    return track;
}

}  // namespace headmotion
