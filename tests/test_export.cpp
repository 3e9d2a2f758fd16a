// BVH and glTF export of head motion.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>

#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/export.h"
#include "headmotion/rotation.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::TempDir;

namespace {
MotionTrack sampleTrack(int n) {
    Eigen::Matrix3Xd rotvec(3, n);
    for (int t = 0; t < n; ++t)
        rotvec.col(t) << 0.2 * std::sin(0.05 * t), 0.4 * std::cos(0.03 * t), -0.1 * std::sin(0.11 * t + 1);
    return gridTrack(rotvec, kFrameRate, 0.0, "sample");
}

std::string base64Decode(const std::string& s) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        return c == '+' ? 62 : c == '/' ? 63 : -1;
    };
    std::string out;
    int buf = 0, bits = 0;
    for (char c : s) {
        const int v = val(c);
        if (v < 0) continue;
        buf = (buf << 6) | v;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out += char((buf >> bits) & 0xff);
        }
    }
    return out;
}
}  // namespace

TEST(Export, BvhReadsBackAsTheSameRotations) {
    TempDir dir;
    const MotionTrack m = sampleTrack(250);
    exportBvh(m, dir.file("h.bvh"));
    const Bvh b = readBvh(dir.file("h.bvh"));
    EXPECT_EQ(b.frames(), 250);
    EXPECT_NEAR(b.rate(), 100.0, 1e-6);
    const int head = findJoint(b, "Head");
    EXPECT_EQ(b.joints[std::size_t(head)].channels.size() >= 3, true);
    const std::string text = test::readFile(dir.file("h.bvh"));
    EXPECT_NE(text.find("Zrotation Yrotation Xrotation"), std::string::npos) << "Euler order written in the file";
    for (int t = 0; t < 250; t += 7) {
        const Eigen::Quaterniond q = localRotation(b, head, t);
        EXPECT_LT(angleBetween(q, quatFromRotvec(m.rotvec.col(t))), 1e-5) << "frame " << t;
    }
}

TEST(Export, GltfIsValidWithRightAccessors) {
    TempDir dir;
    const MotionTrack m = sampleTrack(123);
    exportGltf(m, dir.file("h.gltf"));
    const auto j = nlohmann::json::parse(test::readFile(dir.file("h.gltf")));
    EXPECT_EQ(j["asset"]["version"], "2.0");
    ASSERT_EQ(j["nodes"].size(), 2u);
    EXPECT_EQ(j["nodes"][0]["name"], "Neck");
    EXPECT_EQ(j["nodes"][1]["name"], "Head");
    const auto& acc = j["accessors"];
    EXPECT_EQ(acc[0]["count"], 123);
    EXPECT_EQ(acc[0]["type"], "SCALAR");
    EXPECT_EQ(acc[1]["count"], 123);
    EXPECT_EQ(acc[1]["type"], "VEC4");
    EXPECT_NEAR(acc[0]["max"][0].get<double>(), 1.22, 1e-6);
    const auto& ch = j["animations"][0]["channels"][0];
    EXPECT_EQ(ch["target"]["path"], "rotation");
    EXPECT_EQ(ch["target"]["node"], 1);
    EXPECT_EQ(j["animations"][0]["samplers"][0]["interpolation"], "LINEAR");
    // The buffer decodes to the declared length and holds the rotations (x, y, z, w).
    const std::string uri = j["buffers"][0]["uri"];
    const std::string bytes = base64Decode(uri.substr(uri.find(',') + 1));
    ASSERT_EQ(bytes.size(), j["buffers"][0]["byteLength"].get<std::size_t>());
    ASSERT_EQ(bytes.size(), 123u * 20u);
    float q[4];
    std::memcpy(q, bytes.data() + 123 * 4 + 50 * 16, 16);
    const Eigen::Quaterniond ref = quatFromRotvec(m.rotvec.col(50));
    const double dot = std::abs(q[0] * ref.x() + q[1] * ref.y() + q[2] * ref.z() + q[3] * ref.w());
    EXPECT_NEAR(dot, 1.0, 1e-6);
}

TEST(Export, GlbContainer) {
    const std::string glb = glbBytes(sampleTrack(10));
    ASSERT_GE(glb.size(), 28u);
    EXPECT_EQ(glb.substr(0, 4), "glTF");
    uint32_t length;
    std::memcpy(&length, glb.data() + 8, 4);
    EXPECT_EQ(length, glb.size());
    EXPECT_EQ(glb.size() % 4, 0u);
}

TEST(Export, EmptyMotionIsAnError) {
    MotionTrack m;
    m.source = "empty.csv";
    EXPECT_THROW(gltfText(m), InputError);
}

TEST(Export, CliBvhAndGltfFromPredictionCsv) {
    TempDir dir;
    std::string csv = "time,rx,ry,rz,speaking\n";
    for (int t = 0; t < 100; ++t)
        csv += std::to_string(t / 100.0) + "," + std::to_string(0.1 * std::sin(t * 0.1)) + ",0.05,0,1\n";
    test::writeFile(dir.file("p.csv"), csv);
    const auto probe = test::runCli("export --help");
    ASSERT_EQ(probe.exitCode, 0) << probe.err;
    auto r = test::runCli("export --motion " + dir.file("p.csv") + " --format bvh --out " + dir.file("p.bvh"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBvh(dir.file("p.bvh")).frames(), 100);
    r = test::runCli("export --motion " + dir.file("p.csv") + " --format gltf --out " + dir.file("p.gltf"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(test::readFile(dir.file("p.gltf")))["accessors"][0]["count"], 100);
}
