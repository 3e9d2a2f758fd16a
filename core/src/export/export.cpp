// BVH and glTF 2.0 export of head motion (export.h).
#include "headmotion/export.h"

#include <nlohmann/json.hpp>

#include <cstring>

#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/rotation.h"
#include "headmotion/table.h"

namespace headmotion {

MotionTrack readMotionForExport(const std::string& path) { return loadMotion(path); }

void exportBvh(const MotionTrack& motion, const std::string& path) {
    if (motion.frames() == 0) failInput(motion.source.empty() ? path : motion.source, "", "no frames to export");
    writeBvh(path, headSkeletonBvh(motion));
}

namespace {

std::string base64(const std::string& bytes) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) | (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint8_t(bytes[i + 2]);
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += table[(v >> 6) & 63];
        out += table[v & 63];
    }
    if (i < bytes.size()) {
        uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
        if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// The binary buffer (times then quaternions) and the JSON that describes it.
struct Clip {
    std::string buffer;
    nlohmann::ordered_json json;
};

Clip makeClip(const MotionTrack& motion) {
    const Eigen::Index n = motion.frames();
    if (n == 0) failInput(motion.source.empty() ? "motion" : motion.source, "", "no frames to export");
    if (!(motion.rate > 0)) failInput(motion.source, "", "the motion has no rate");
    const std::size_t frames = static_cast<std::size_t>(n);
    std::vector<float> times(frames), quats(4 * frames);
    std::vector<Eigen::Quaterniond> q(frames);
    for (Eigen::Index k = 0; k < n; ++k) {
        const bool valid = motion.valid.empty() || motion.valid[std::size_t(k)];
        if (valid && !motion.rotvec.col(k).allFinite()) failInput(motion.source, atFrame(k), "rotation is not finite");
        q[std::size_t(k)] = valid ? quatFromRotvec(motion.rotvec.col(k)) : Eigen::Quaterniond::Identity();
    }
    makeHemisphereContinuous(q);
    for (Eigen::Index k = 0; k < n; ++k) {
        times[std::size_t(k)] = float(double(k) / motion.rate);
        const auto& x = q[std::size_t(k)];
        quats[std::size_t(4 * k + 0)] = float(x.x());
        quats[std::size_t(4 * k + 1)] = float(x.y());
        quats[std::size_t(4 * k + 2)] = float(x.z());
        quats[std::size_t(4 * k + 3)] = float(x.w());
    }
    Clip c;
    const std::size_t tBytes = times.size() * 4, qBytes = quats.size() * 4;
    c.buffer.resize(tBytes + qBytes);
    std::memcpy(c.buffer.data(), times.data(), tBytes);
    std::memcpy(c.buffer.data() + tBytes, quats.data(), qBytes);

    using J = nlohmann::ordered_json;
    J& j = c.json;
    j["asset"] = {{"version", "2.0"}, {"generator", "headmotion"}};
    j["scene"] = 0;
    j["scenes"] = J::array({{{"name", "head_motion"}, {"nodes", {0}}}});
    j["nodes"] = J::array({{{"name", "Neck"}, {"translation", {0.0, 1.5, 0.0}}, {"children", {1}}},
                           {{"name", "Head"}, {"translation", {0.0, 0.1, 0.0}}}});
    j["buffers"] = J::array({{{"byteLength", c.buffer.size()}}});
    j["bufferViews"] = J::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", tBytes}},
                                 {{"buffer", 0}, {"byteOffset", tBytes}, {"byteLength", qBytes}}});
    j["accessors"] = J::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", n}, {"type", "SCALAR"},
                                {"min", {times.front()}}, {"max", {times.back()}}},
                               {{"bufferView", 1}, {"componentType", 5126}, {"count", n}, {"type", "VEC4"}}});
    j["animations"] = J::array({{{"name", "head_motion"},
                                 {"samplers", J::array({{{"input", 0}, {"output", 1}, {"interpolation", "LINEAR"}}})},
                                 {"channels", J::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}}})}}});
    j["extras"] = {{"source", motion.source}, {"rate", motion.rate},
                   {"convention", "Head local rotation = exp(rotation vector rx, ry, rz) in the Neck frame, Y up"}};
    return c;
}

}  // namespace

std::string gltfText(const MotionTrack& motion) {
    Clip c = makeClip(motion);
    c.json["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(c.buffer);
    return c.json.dump(1) + "\n";
}

std::string glbBytes(const MotionTrack& motion) {
    Clip c = makeClip(motion);
    std::string json = c.json.dump();
    while (json.size() % 4) json += ' ';
    std::string bin = c.buffer;
    while (bin.size() % 4) bin += '\0';
    auto u32 = [](std::string& s, uint32_t v) {
        for (int i = 0; i < 4; ++i) s += char((v >> (8 * i)) & 0xff);
    };
    std::string out;
    u32(out, 0x46546C67u);  // "glTF"
    u32(out, 2);
    u32(out, uint32_t(12 + 8 + json.size() + 8 + bin.size()));
    u32(out, uint32_t(json.size()));
    u32(out, 0x4E4F534Au);  // "JSON"
    out += json;
    u32(out, uint32_t(bin.size()));
    u32(out, 0x004E4942u);  // "BIN\0"
    out += bin;
    return out;
}

void exportGltf(const MotionTrack& motion, const std::string& path) {
    const bool glb = path.size() >= 4 && path.substr(path.size() - 4) == ".glb";
    const std::string bytes = glb ? glbBytes(motion) : gltfText(motion);
    writeFileAtomically(path, [&](std::ostream& o) { o.write(bytes.data(), std::streamsize(bytes.size())); });
}

}  // namespace headmotion
