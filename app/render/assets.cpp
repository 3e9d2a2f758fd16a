#include "assets.h"
#include "build_paths.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <glm/gtc/quaternion.hpp>

#include "headmotion/error.h"
#include "headmotion/frame_rate.h"
#include "headmotion/motion_csv.h"
#include "headmotion/table.h"

namespace headmotion::render {

namespace fs = std::filesystem;

std::string projectAssetDirectory() { return std::string(HEADMOTION_SOURCE_DIR) + "/assets"; }

std::vector<std::string> assetSearchPath(const std::string& option) {
    std::vector<std::string> dirs;
    if (!option.empty()) dirs.push_back(option);
    if (const char* env = std::getenv("HEADMOTION_ASSETS"); env && *env) dirs.push_back(env);
    if (const std::string shared = sharedDirectory(); !shared.empty()) dirs.push_back(shared + "/assets");
    dirs.push_back(projectAssetDirectory());
    return dirs;
}

std::string defaultHeadPath(const std::string& option) {
    std::error_code ec;
    std::string searched;
    for (const std::string& dir : assetSearchPath(option)) {
        for (const char* name : {"ict-facekit/ict_head_skinned.glb", "fallback_head.glb"}) {
            const std::string p = dir + "/" + name;
            if (fs::is_regular_file(p, ec)) return p;
        }
        searched += (searched.empty() ? "" : ", ") + dir;
    }
    failInput(searched, "", "no head asset (ict-facekit/ict_head_skinned.glb or fallback_head.glb) in these folders");
}

double MotionClip::end() const {
    if (times.empty()) return 0.0;
    const double step = times.size() > 1 ? (times.back() - times.front()) / double(times.size() - 1) : kFrameSeconds;
    return times.back() + step;
}

glm::vec3 MotionClip::sample(double t) const {
    if (times.empty()) return glm::vec3(0.0f);
    if (t <= times.front()) return rotvecs.front();
    if (t >= times.back()) return rotvecs.back();
    const std::size_t hi = std::size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin());
    const std::size_t lo = hi - 1;
    const float a = float((t - times[lo]) / (times[hi] - times[lo]));
    auto quat = [](const glm::vec3& r) {
        const float angle = glm::length(r);
        return angle < 1e-9f ? glm::quat(1, 0, 0, 0) : glm::angleAxis(angle, r / angle);
    };
    const glm::quat q = glm::slerp(quat(rotvecs[lo]), quat(rotvecs[hi]), a);
    const glm::quat qp = q.w < 0 ? -q : q;
    const float angle = 2.0f * std::atan2(glm::length(glm::vec3(qp.x, qp.y, qp.z)), qp.w);
    const glm::vec3 axis(qp.x, qp.y, qp.z);
    const float s = glm::length(axis);
    return s < 1e-9f ? glm::vec3(0.0f) : axis / s * angle;
}

MotionClip readMotionClip(const std::string& name, const std::string& path) {
    const MotionCsv m = readMotionCsv(path);
    if (takesOf(m).size() > 1)
        failInput(path, "", "holds rows of several takes; give one take's rows (headmotion render --experiment DIR --take K does)");
    return motionClip(name, path, m);
}

MotionClip motionClip(const std::string& name, const std::string& path, const MotionCsv& rows) {
    MotionClip clip;
    clip.name = name;
    clip.path = path;
    clip.times = rows.time;
    // A frame without a measurement (valid 0) takes the slerp of the measured frames around it.
    MotionClip measured;
    for (Eigen::Index i = 0; i < rows.rows(); ++i) {
        clip.rotvecs.push_back(glm::vec3(glm::dvec3(rows.rotvec(0, i), rows.rotvec(1, i), rows.rotvec(2, i))));
        if (rows.valid.empty() || rows.valid[std::size_t(i)]) {
            measured.times.push_back(rows.time[std::size_t(i)]);
            measured.rotvecs.push_back(clip.rotvecs.back());
        }
    }
    if (measured.times.size() < clip.times.size())
        for (std::size_t i = 0; i < clip.times.size(); ++i)
            if (!rows.valid[i]) clip.rotvecs[i] = measured.sample(clip.times[i]);
    return clip;
}

}  // namespace headmotion::render
