// The renderer as a library: glTF loading and its errors, the pose convention (projected nose
// tip), LOD, and golden images rendered headless (OSMesa) against tests/render/golden/.
// HEADMOTION_UPDATE_GOLDEN=1 rewrites the golden PNGs (tests/render/update_golden.sh).
#include <gtest/gtest.h>
#include "build_paths.h"

#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "fxaa.h"
#include "head_model.h"
#include "headmotion/error.h"
#include "headless_gl.h"
#include "osmesa_context.h"
#include "render_test_util.h"
#include "renderer.h"
#include "video_writer.h"
#include "compose.h"

using namespace headmotion;
using namespace headmotion::render;
using namespace headmotion::test;

namespace {

constexpr float kDeg = 3.14159265f / 180.0f;

// The vertex with the largest z at rest among the first mesh's first primitive: the nose tip
// of a head facing +Z.
struct NoseTip {
    int node = -1;
    uint32_t vertex = 0;
};
NoseTip noseTip(const HeadModel& m) {
    NoseTip best;
    float z = -1e30f;
    const PoseMatrices rest = computePose(m, glm::vec3(0.0f));
    for (std::size_t n = 0; n < m.nodes.size(); ++n) {
        if (m.nodes[n].mesh < 0) continue;
        const Primitive& p = m.meshes[m.nodes[n].mesh].primitives[0];
        for (uint32_t v = 0; v < p.positions.size(); ++v) {
            const glm::vec3 q = posedVertex(m, rest, {}, int(n), 0, v);
            if (q.z > z) { z = q.z; best = {int(n), v}; }
        }
    }
    return best;
}

glm::vec2 projectedNose(const HeadModel& m, const NoseTip& tip, const glm::vec3& rotvec) {
    const Camera cam = frameHead(m.bounds, 1.0f);
    const PoseMatrices pose = computePose(m, rotvec);
    return projectToPixels(cam, posedVertex(m, pose, {rotvec, 0.0f}, tip.node, 0, tip.vertex), 256, 256);
}

void checkConvention(const HeadModel& m) {
    const NoseTip tip = noseTip(m);
    ASSERT_GE(tip.node, 0);
    const glm::vec2 rest = projectedNose(m, tip, {0, 0, 0});
    const glm::vec2 yaw = projectedNose(m, tip, {0, 20 * kDeg, 0});
    const glm::vec2 yawNeg = projectedNose(m, tip, {0, -20 * kDeg, 0});
    const glm::vec2 pitch = projectedNose(m, tip, {15 * kDeg, 0, 0});
    const glm::vec2 pitchNeg = projectedNose(m, tip, {-15 * kDeg, 0, 0});
    // +yaw turns the face to the head's left = the viewer's right: the nose moves right.
    EXPECT_GT(yaw.x - rest.x, 5.0f) << "+20 degrees of yaw must move the nose to the viewer's right";
    EXPECT_LT(yawNeg.x - rest.x, -5.0f);
    EXPECT_LT(std::abs(yaw.y - rest.y), std::abs(yaw.x - rest.x));
    // +pitch nods down: the nose moves down the image (pixel y grows).
    EXPECT_GT(pitch.y - rest.y, 3.0f) << "+15 degrees of pitch must move the nose down";
    EXPECT_LT(pitchNeg.y - rest.y, -3.0f);
    EXPECT_LT(std::abs(pitch.x - rest.x), 1.0f);
}

std::vector<uint8_t> renderOne(const HeadModel& model, const HeadPose& pose, int size = 256, int samples = 4) {
    HeadRenderer renderer(model, shaderDirectory());
    OffscreenTarget target(size, size, samples);
    HeadInstance head;
    head.viewport = {0, 0, size, size};
    head.camera = frameHead(model.bounds, 1.0f);
    head.pose = pose;
    target.begin();
    renderer.draw({head}, size);
    return target.finish();
}

void checkGolden(const std::string& name, const std::vector<uint8_t>& rgba, int size) {
    const std::string path = std::string(HEADMOTION_GOLDEN_DIR) + "/" + name + ".png";
    if (const char* u = std::getenv("HEADMOTION_UPDATE_GOLDEN"); u && std::string(u) == "1") {
        writePng(path, size, size, rgba);
        GTEST_SKIP() << "wrote " << path;
    }
    ASSERT_TRUE(fileExists(path)) << path << " missing: run tests/render/update_golden.sh";
    int w = 0, h = 0;
    const std::vector<uint8_t> golden = readPng(path, w, h);
    ASSERT_EQ(w, size);
    ASSERT_EQ(h, size);
    const ImageDifference d = compareImages(rgba, golden);
    // Rasterisation may differ by a pixel along edges between Mesa versions; shape changes not.
    EXPECT_LT(d.meanAbs, 1.5) << name;
    EXPECT_LT(d.fractionOver, 0.01) << name;
    if (d.fractionOver >= 0.01) writePng(::testing::TempDir() + "/" + name + "-actual.png", size, size, rgba);
}

}  // namespace

TEST(HeadModel, FallbackHeadHasTheSkinTheMorphAndTheHeadPivot) {
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    ASSERT_EQ(m.skins.size(), 1u);
    ASSERT_EQ(m.skins[0].joints.size(), 2u);
    EXPECT_EQ(m.nodes[m.skins[0].joints[0]].name, "NeckBase");
    EXPECT_EQ(m.nodes[m.skins[0].joints[1]].name, "Head");
    ASSERT_GE(m.headNode, 0);
    EXPECT_EQ(m.nodes[m.headNode].name, "Head");
    EXPECT_NEAR(m.pivot.y, -7.0f, 1e-4f);
    ASSERT_EQ(m.meshes.size(), 1u);
    EXPECT_GE(m.meshes[0].jawOpenTarget, 0);
    EXPECT_GT(m.triangleCount(), 5000u);
    EXPECT_LT(std::filesystem::file_size(fallbackHeadPath()), 1u << 20);
}

TEST(HeadModel, FallbackToolWritesAHeadThatLoads) {
    TempDir dir;
    const CommandResult r = run(std::string(HEADMOTION_MAKE_FALLBACK_HEAD) + " " + shellQuote(dir.file("h.glb")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const HeadModel m = loadHeadModel(dir.file("h.glb"));
    EXPECT_EQ(m.triangleCount(), loadHeadModel(fallbackHeadPath()).triangleCount()) << "assets/fallback_head.glb is stale: rebuild target fallback_head_asset";
}

// The glTF validator warns (ACCESSOR_JOINTS_USED_ZERO_WEIGHT) for a slot that names a joint
// other than 0 with weight 0; the committed fallback head has none.
TEST(HeadModel, FallbackHeadNamesNoJointWithZeroWeight) {
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    long slots = 0;
    for (const Mesh& mesh : m.meshes)
        for (const Primitive& p : mesh.primitives)
            for (std::size_t v = 0; v < p.joints.size(); ++v)
                for (int k = 0; k < 4; ++k, ++slots)
                    ASSERT_FALSE(p.weights[v][k] == 0.0f && p.joints[v][k] != 0) << "vertex " << v << " slot " << k;
    EXPECT_GT(slots, 1000);
}

TEST(HeadModel, JawOpenMovesTheChinDownAndNotTheForehead) {
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    const PoseMatrices rest = computePose(m, glm::vec3(0.0f));
    const int node = 0;
    const Primitive& p = m.meshes[0].primitives[0];
    float chinDrop = 0.0f, foreheadMove = 0.0f;
    for (uint32_t v = 0; v < p.positions.size(); ++v) {
        const glm::vec3 closed = posedVertex(m, rest, {{}, 0.0f}, node, 0, v);
        const glm::vec3 open = posedVertex(m, rest, {{}, 1.0f}, node, 0, v);
        if (closed.y < -6.0f && closed.z > 5.0f) chinDrop = std::max(chinDrop, closed.y - open.y);
        if (closed.y > 3.0f) foreheadMove = std::max(foreheadMove, glm::length(open - closed));
    }
    EXPECT_GT(chinDrop, 1.0f);
    EXPECT_LT(foreheadMove, 1e-4f);
}

TEST(HeadModel, ConventionOnTheFallbackHead) { checkConvention(loadHeadModel(fallbackHeadPath())); }

TEST(HeadModel, ConventionOnTheIctHead) {
    const std::string ict = ictHeadPath();
    if (ict.empty()) GTEST_SKIP() << "../shared/assets not here";
    const HeadModel m = loadHeadModel(ict);
    EXPECT_EQ(m.nodes[m.headNode].name, "Head");
    EXPECT_NEAR(m.pivot.y, -4.0f, 1e-4f);
    EXPECT_EQ(m.meshes[0].primitives.size(), 8u);
    EXPECT_EQ(m.meshes[0].jawOpenTarget, 0);
    checkConvention(m);
}

TEST(HeadModel, RollTipsTheTopOfTheHeadTowardsItsRightShoulder) {
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    const PoseMatrices rest = computePose(m, glm::vec3(0.0f)), rolled = computePose(m, {0, 0, 15 * kDeg});
    // The top pole of the head (vertex 0 of the head primitive).
    const glm::vec3 a = posedVertex(m, rest, {}, 0, 0, 0), b = posedVertex(m, rolled, {{0, 0, 15 * kDeg}, 0}, 0, 0, 0);
    EXPECT_LT(b.x - a.x, -1.0f) << "+roll moves the crown towards -X (the head's right)";
}

TEST(HeadModel, LevelOfDetailKeepsShapeSkinAndMorphs) {
    const std::string path = ictHeadPath().empty() ? fallbackHeadPath() : ictHeadPath();
    const HeadModel full = loadHeadModel(path);
    const HeadModel lod = simplifyHead(full, 0.25f);
    EXPECT_LT(lod.triangleCount(), std::size_t(0.32 * double(full.triangleCount())));
    EXPECT_GT(lod.triangleCount(), std::size_t(0.10 * double(full.triangleCount())));
    EXPECT_LT(glm::length(lod.bounds.size() - full.bounds.size()), 0.02f * glm::length(full.bounds.size()));
    for (const Primitive& p : lod.meshes[0].primitives) {
        EXPECT_EQ(p.joints.size(), p.positions.size());
        ASSERT_FALSE(p.targets.empty());
        EXPECT_EQ(p.targets[0].positionDelta.size(), p.positions.size());
        for (uint32_t i : p.indices) ASSERT_LT(i, p.positions.size());
    }
}

TEST(HeadModel, GltfWithExternalBufferAndTextureAndNoNormalsOrSkin) {
    TempDir dir;
    const std::vector<uint8_t> red = {230, 20, 20, 255, 230, 20, 20, 255, 230, 20, 20, 255, 230, 20, 20, 255};
    writePng(dir.file("red.png"), 2, 2, red);
    writeQuadGltf(dir.path(), "quad.bin", true);
    LoadOptions opt;
    opt.hasPivot = true;
    opt.pivot = {0, -1, 0};
    const HeadModel m = loadHeadModel(dir.file("quad.gltf"), opt);
    EXPECT_EQ(m.headNode, -1);
    ASSERT_EQ(m.images.size(), 1u);
    EXPECT_EQ(m.materials[0].baseColorImage, 0);
    EXPECT_NEAR(m.meshes[0].primitives[0].normals[0].z, 1.0f, 1e-5f) << "normals computed when missing";
    // Rigid rotation about the user's pivot: the corner (1,1,0) turned 90 degrees about Y through (0,-1,0).
    const PoseMatrices pose = computePose(m, {0, 90 * kDeg, 0});
    const glm::vec3 corner = posedVertex(m, pose, {}, 0, 0, 2);
    EXPECT_NEAR(corner.x, 0.0f, 1e-4f);
    EXPECT_NEAR(corner.y, 1.0f, 1e-4f);
    EXPECT_NEAR(corner.z, -1.0f, 1e-4f);

    OsMesaContext gl;
    const std::vector<uint8_t> img = renderOne(m, {}, 64);
    const uint8_t* centre = &img[(32 * 64 + 32) * 4];
    EXPECT_GT(int(centre[0]), 2 * int(centre[1]) + 20) << "the base-colour texture is red";
}

TEST(HeadModel, MissingBufferNamesTheFile) {
    TempDir dir;
    writeQuadGltf(dir.path(), "missing.bin", false);
    try {
        loadHeadModel(dir.file("quad.gltf"));
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(dir.file("quad.gltf")), std::string::npos) << msg;
        EXPECT_NE(msg.find("missing.bin"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

TEST(HeadModel, TruncatedGlbSaysTruncated) {
    TempDir dir;
    const std::string bytes = readFile(fallbackHeadPath());
    writeFile(dir.file("cut.glb"), bytes.substr(0, bytes.size() / 2));
    try {
        loadHeadModel(dir.file("cut.glb"));
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cut.glb"), std::string::npos) << e.what();
    }
}

TEST(HeadModel, UnsupportedRequiredExtensionsAreNamed) {
    for (const std::string ext : {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_texture_basisu"}) {
        TempDir dir;
        writeQuadGltf(dir.path(), "quad.bin", false, "\"extensionsUsed\":[\"" + ext + "\"],\"extensionsRequired\":[\"" + ext + "\"],");
        try {
            loadHeadModel(dir.file("quad.gltf"));
            FAIL() << "no error for " << ext;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(ext), std::string::npos) << e.what();
        }
    }
}

TEST(HeadModel, JointIndexPastTheSkinIsRejected) {
    // Corrupt one JOINTS_0 byte of the fallback head (joints are u8 VEC4 there) to 7.
    std::string bytes = readFile(fallbackHeadPath());
    const std::string needle = std::string("\0\1\0\0", 4);
    const std::size_t json = 20 + *reinterpret_cast<const uint32_t*>(&bytes[12]);
    const std::size_t at = bytes.find(needle, json + 8);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 1] = 7;
    TempDir dir;
    writeFile(dir.file("bad.glb"), bytes);
    EXPECT_THROW(loadHeadModel(dir.file("bad.glb")), InputError);
}

// The golden images hold on both headless GL paths (headless_gl.h).
std::vector<GlChoice> glPaths() {
    if (eglVendorInstalled()) return {GlChoice::kOsMesa, GlChoice::kEgl};
    return {GlChoice::kOsMesa};
}

TEST(RenderGolden, FallbackHeadNeutralAndJawOpen) {
    for (GlChoice path : glPaths()) {
        SCOPED_TRACE(glChoiceName(path));
        HeadlessGl gl(path);
        const HeadModel m = loadHeadModel(fallbackHeadPath());
        const std::vector<uint8_t> neutral = renderOne(m, {});
        EXPECT_GT(foregroundFraction(neutral, 0, 0, 256, 256, 256), 0.15) << "the fallback head is drawn";
        checkGolden("fallback_neutral", neutral, 256);
        const std::vector<uint8_t> open = renderOne(m, {{0, 0, 0}, 1.0f});
        EXPECT_GT(compareImages(neutral, open).fractionOver, 0.003) << "jawOpen changes the picture";
        checkGolden("fallback_jaw_open", open, 256);
    }
}

// The post-process filter's picture (single-sampled, then FXAA over the whole frame), so a change
// to the filter or to what it is fed shows.
TEST(RenderGolden, FallbackHeadWithFxaa) {
    OsMesaContext gl;
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    const std::vector<uint8_t> hard = renderOne(m, {{0, 0.3f, 0}, 0.3f}, 256, 0);
    std::vector<uint8_t> smooth = hard;
    fxaa(smooth, 256, 256, {{0, 0, 256, 256}});
    EXPECT_GT(compareImages(hard, smooth).fractionOver, 0.002) << "the filter changes the edges";
    checkGolden("fallback_fxaa", smooth, 256);
}

TEST(RenderGolden, IctHeadAtKnownRotations) {
    const std::string ict = ictHeadPath();
    if (ict.empty()) GTEST_SKIP() << "../shared/assets not here";
    const HeadModel m = loadHeadModel(ict);
    struct Case { const char* name; HeadPose pose; };
    const Case cases[] = {
        {"ict_neutral", {{0, 0, 0}, 0.0f}},
        {"ict_yaw_plus20", {{0, 20 * kDeg, 0}, 0.0f}},
        {"ict_pitch_plus15", {{15 * kDeg, 0, 0}, 0.0f}},
        {"ict_roll_plus15_jaw", {{0, 0, 15 * kDeg}, 0.7f}},
    };
    for (GlChoice path : glPaths()) {
        SCOPED_TRACE(glChoiceName(path));
        HeadlessGl gl(path);
        std::vector<std::vector<uint8_t>> images;
        for (const Case& c : cases) {
            images.push_back(renderOne(m, c.pose));
            checkGolden(c.name, images.back(), 256);
        }
        // The cases differ from each other far beyond the tolerance, so the comparison has teeth.
        for (std::size_t i = 1; i < images.size(); ++i) EXPECT_GT(compareImages(images[0], images[i]).fractionOver, 0.03) << cases[i].name;
    }
}

TEST(RenderSpeed, LevelOfDetailFollowsTheHeadsSizeOnScreen) {
    const HeadModel m = loadHeadModel(ictHeadPath().empty() ? fallbackHeadPath() : ictHeadPath());
    auto ratioIn = [&](const Viewport& cell) {
        return lodRatioForHeight(headPixelHeight(m, frameHead(m.bounds, float(cell.width) / float(cell.height)), cell.height));
    };
    const float single = ratioIn(gridLayout(1, 1280, 720)[0]);
    const float grid4 = ratioIn(gridLayout(4, 1280, 720)[0]);
    const float grid9 = ratioIn(gridLayout(9, 1280, 720)[0]);
    EXPECT_EQ(single, 1.0f) << "one large head keeps every triangle";
    EXPECT_EQ(ratioIn(gridLayout(2, 1280, 720)[0]), 1.0f) << "two heads side by side are as tall as one";
    // A 640x360 cell: about a quarter (the triangle density on screen of the full 720p head).
    EXPECT_GT(grid4, 0.18f);
    EXPECT_LT(grid4, 0.33f);
    EXPECT_LT(grid9, grid4);
    EXPECT_GE(grid9, 0.1f);
}

TEST(RenderSpeed, ScreenRectHoldsEveryPosedVertex) {
    const HeadModel m = loadHeadModel(ictHeadPath().empty() ? fallbackHeadPath() : ictHeadPath());
    const Viewport cell = gridLayout(4, 1280, 720)[3];
    const Camera cam = frameHead(m.bounds, float(cell.width) / float(cell.height));
    const glm::vec3 poses[] = {{0, 0, 0}, {0, 0.6f, 0}, {0, -0.6f, 0}, {0.45f, 0, 0}, {-0.45f, 0.3f, 0.3f}, {0.2f, -0.4f, -0.35f}};
    for (const glm::vec3& r : poses) {
        const Viewport box = headScreenRect(m, cam, r, cell);
        EXPECT_LT(double(box.width) * box.height, 0.8 * double(cell.width) * cell.height) << "the box is smaller than the cell";
        const PoseMatrices pm = computePose(m, r);
        int outside = 0;
        for (std::size_t n = 0; n < m.nodes.size(); ++n) {
            if (m.nodes[n].mesh < 0) continue;
            const Mesh& mesh = m.meshes[m.nodes[n].mesh];
            for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
                for (uint32_t v = 0; v < mesh.primitives[p].positions.size(); ++v) {
                    const glm::vec2 px = projectToPixels(cam, posedVertex(m, pm, {r, 1.0f}, int(n), int(p), v), cell.width, cell.height) +
                                         glm::vec2(cell.x, cell.y);
                    outside += px.x < box.x || px.y < box.y || px.x > box.x + box.width || px.y > box.y + box.height;
                }
        }
        EXPECT_EQ(outside, 0) << "rotation " << r.x << "," << r.y << "," << r.z;
    }
}

TEST(RenderSpeed, CullingAndBoxResolveDrawTheSamePicture) {
    OsMesaContext gl;
    const HeadModel m = simplifyHead(loadHeadModel(ictHeadPath().empty() ? fallbackHeadPath() : ictHeadPath()), 0.25f);
    HeadRenderer renderer(m, shaderDirectory());
    const int w = 480, h = 270;
    OffscreenTarget target(w, h, 4);
    const std::vector<Viewport> cells = gridLayout(4, w, h);
    const glm::vec3 poses[] = {{0, 0.35f, 0}, {0.26f, 0, 0}, {0, 0, 0.26f}, {-0.2f, -0.4f, 0.1f}};
    std::vector<HeadInstance> heads(4);
    std::vector<Viewport> boxes;
    for (int i = 0; i < 4; ++i) {
        heads[i].viewport = cells[i];
        heads[i].camera = frameHead(m.bounds, float(cells[i].width) / float(cells[i].height));
        heads[i].pose = {poses[i], i == 2 ? 0.7f : 0.0f};
        heads[i].clear = false;
        heads[i].cullBackFaces = false;
        boxes.push_back(headScreenRect(m, heads[i].camera, poses[i], cells[i]));
    }
    target.begin(heads[0].background);
    renderer.draw(heads, h);
    const std::vector<uint8_t> reference = target.finish();
    for (auto& head : heads) head.cullBackFaces = true;
    target.begin(heads[0].background);
    renderer.draw(heads, h);
    std::vector<uint8_t> fast;
    target.finish(fast, boxes);
    for (int i = 0; i < 4; ++i) EXPECT_GT(foregroundFraction(fast, cells[i].x, cells[i].y, cells[i].width, cells[i].height, w), 0.08);
    const ImageDifference d = compareImages(reference, fast, 8);
    EXPECT_LT(d.meanAbs, 0.05);
    EXPECT_LT(d.fractionOver, 0.0005);
}

TEST(RenderSpeed, MouthInteriorCanBeSimplifiedFurtherThanTheFace) {
    const std::string ict = ictHeadPath();
    if (ict.empty()) GTEST_SKIP() << "../shared/assets not here";
    const HeadModel full = loadHeadModel(ict);
    const HeadModel same = simplifyHead(full, 0.25f), lower = simplifyHead(full, 0.25f, 0.08f);
    int interior = 0;
    for (std::size_t p = 0; p < full.meshes[0].primitives.size(); ++p) {
        const int material = full.meshes[0].primitives[p].material;
        const std::size_t a = same.meshes[0].primitives[p].indices.size(), b = lower.meshes[0].primitives[p].indices.size();
        if (isMouthInterior(full, material)) {
            ++interior;
            EXPECT_LT(double(b), 0.6 * double(a)) << full.materials[material].name;
        } else {
            EXPECT_EQ(a, b) << full.materials[material].name << " keeps the head's ratio";
        }
    }
    EXPECT_EQ(interior, 2) << "the ICT head's teeth and gums/tongue";
}

namespace {
// The fallback head with its jaw's morph target (the first) renamed: its GLB's JSON chunk
// rewritten (padded with spaces to 4 bytes, as the format wants) and the binary chunk kept.
std::string fallbackHeadWithMorphNamed(const TempDir& dir, const std::string& name) {
    const std::string glb = readFile(fallbackHeadPath());
    auto u32 = [&](std::size_t at) { uint32_t v; std::memcpy(&v, glb.data() + at, 4); return v; };
    const uint32_t jsonLength = u32(12);
    std::string json = glb.substr(20, jsonLength);
    const std::size_t at = json.find("\"targetNames\":[\"jawOpen\"");
    EXPECT_NE(at, std::string::npos);
    json.replace(at, 24, "\"targetNames\":[\"" + name + "\"");
    while (json.size() % 4) json += ' ';
    const std::string rest = glb.substr(20 + jsonLength);
    std::string out = glb.substr(0, 12);
    auto put = [&](std::size_t at, uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
    const uint32_t lengths[2] = {uint32_t(json.size()), 0x4E4F534Au};  // chunk length, "JSON"
    out += std::string(reinterpret_cast<const char*>(lengths), 8) + json + rest;
    put(8, uint32_t(out.size()));
    const std::string path = dir.file(name + ".glb");
    writeFile(path, out);
    return path;
}
}  // namespace

// The jaw opens through a morph target found by name (jawOpen, mouthOpen, viseme_aa, MouthOpen,
// any case) or the one --jaw-morph names; a head with none keeps its mouth closed and says so.
TEST(HeadModel, TheJawIsAMorphTargetFoundByNameOrNone) {
    TempDir dir;
    const HeadModel mouth = loadHeadModel(fallbackHeadWithMorphNamed(dir, "MOUTHOPEN"));
    EXPECT_EQ(mouth.meshes[0].jawOpenTarget, 0);
    EXPECT_EQ(jawDescription(mouth), "jaw: morph target 'MOUTHOPEN'");
    EXPECT_EQ(loadHeadModel(fallbackHeadWithMorphNamed(dir, "viseme_aa")).jawMorph, "viseme_aa");

    const std::string smile = fallbackHeadWithMorphNamed(dir, "smile");
    const HeadModel none = loadHeadModel(smile);
    EXPECT_EQ(none.meshes[0].jawOpenTarget, -1);
    EXPECT_EQ(none.jawMorph, "");
    EXPECT_NE(jawDescription(none).find("jaw: none"), std::string::npos) << jawDescription(none);
    // A jaw-less head is drawn as it is, whatever the pose's jawOpen: no geometry moves.
    const PoseMatrices rest = computePose(none, glm::vec3(0.0f));
    const Primitive& p = none.meshes[0].primitives[0];
    for (uint32_t v = 0; v < p.positions.size(); v += 17)
        ASSERT_EQ(posedVertex(none, rest, {{}, 0.0f}, 0, 0, v), posedVertex(none, rest, {{}, 1.0f}, 0, 0, v)) << v;

    LoadOptions pick;
    pick.jawMorph = "Smile";
    EXPECT_EQ(loadHeadModel(smile, pick).meshes[0].jawOpenTarget, 0);
    pick.jawMorph = "frown";
    EXPECT_EQ(inputErrorOf([&] { loadHeadModel(smile, pick); }),
              smile + ": no morph target named 'frown' (--jaw-morph); the targets are: smile, eyeBlink_L, eyeBlink_R");
}
