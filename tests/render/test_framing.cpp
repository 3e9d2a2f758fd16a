// Framing the head whatever the model (HeadModel::headBounds, frameHead's pan), on the full-body
// test avatar the tests write themselves (test_support.h) and on the default heads: the head
// fills its cell, the head rotation leaves the body in its pose, the jaw follows the audio where
// there is one and nothing moves where there is none. Rendered headless (OSMesa).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "compose.h"
#include "head_model.h"
#include "headmotion/audio.h"
#include "headmotion/features.h"
#include "headmotion/streaming.h"
#include "osmesa_context.h"
#include "render_test_util.h"
#include "renderer.h"

using namespace headmotion;
using namespace headmotion::render;
using namespace headmotion::test;

namespace {

constexpr int kW = 640, kH = 360;  // a cell of a 2x2 grid at 1280x720

std::string avatarPath(const TempDir& dir, const TestAvatarOptions& options = {}) {
    const std::string path = dir.file(std::string(options.skinned ? "avatar" : "statue") + (options.jawMorph ? "" : "-nojaw") + ".glb");
    writeTestAvatar(path, options);
    return path;
}

std::vector<uint8_t> renderCell(const HeadModel& model, const Camera& camera, const HeadPose& pose = {}) {
    HeadRenderer renderer(model, shaderDirectory());
    OffscreenTarget target(kW, kH, 4);
    HeadInstance head;
    head.viewport = {0, 0, kW, kH};
    head.camera = camera;
    head.pose = pose;
    target.begin(head.background);
    renderer.draw({head}, kH);
    return target.finish();
}

// The rows the avatar's skin-coloured head covers (its body is blue, the background grey-blue).
struct Rows {
    int top = -1, bottom = -1;
    int height() const { return top < 0 ? 0 : bottom - top + 1; }
};
Rows skinRows(const std::vector<uint8_t>& rgba) {
    Rows r;
    for (int y = 0; y < kH; ++y) {
        int skin = 0;
        for (int x = 0; x < kW; ++x) {
            const uint8_t* p = &rgba[(std::size_t(y) * kW + x) * 4];
            skin += p[0] > 50 && int(p[0]) > int(p[2]) + 25;
        }
        if (skin >= 2) {
            if (r.top < 0) r.top = y;
            r.bottom = y;
        }
    }
    return r;
}

Camera cellCamera(const Bounds& b, float yaw = 0, float pitch = 0, float zoom = 1, glm::vec2 pan = {}) {
    return frameHead(b, float(kW) / float(kH), yaw, pitch, zoom, pan);
}

bool sameBounds(const Bounds& a, const Bounds& b) { return a.min == b.min && a.max == b.max; }

// The skin joint's name a vertex is mostly weighted to.
std::string mainJoint(const HeadModel& m, int node, int primitive, uint32_t v) {
    const Primitive& p = m.meshes[m.nodes[node].mesh].primitives[primitive];
    int best = 0;
    for (int c = 1; c < 4; ++c)
        if (p.weights[v][c] > p.weights[v][best]) best = c;
    return m.nodes[m.skins[m.nodes[node].skin].joints[p.joints[v][best]]].name;
}

}  // namespace

// The heads the project ships and uses are all head and neck: framed exactly as before.
TEST(HeadFraming, DefaultHeadsFrameTheirWholeBounds) {
    const HeadModel fallback = loadHeadModel(fallbackHeadPath());
    EXPECT_TRUE(sameBounds(fallback.headBounds, fallback.bounds));
    if (const std::string ict = ictHeadPath(); !ict.empty()) {
        const HeadModel m = loadHeadModel(ict);
        EXPECT_TRUE(sameBounds(m.headBounds, m.bounds));
    }
}

TEST(HeadFraming, FullBodyAvatarsHeadFillsItsCell) {
    TempDir dir;
    const HeadModel m = loadHeadModel(avatarPath(dir));
    ASSERT_GE(m.headNode, 0);
    EXPECT_EQ(m.nodes[m.headNode].name, "Head");
    // The head and neck: from the neck's foot to the crown, no wider than the head.
    EXPECT_NEAR(m.headBounds.min.y, 1.45f, 1e-4f);
    EXPECT_NEAR(m.headBounds.max.y, kAvatarHeadCentreY + 0.5f * kAvatarHeadHeight, 1e-4f);
    EXPECT_LT(m.headBounds.size().x, 0.17f);
    EXPECT_GT(m.bounds.size().x, 1.5f) << "the arms are in the model";

    OsMesaContext gl;
    const Rows body = skinRows(renderCell(m, cellCamera(m.bounds)));
    const Rows head = skinRows(renderCell(m, cellCamera(m.headBounds)));
    std::printf("avatar head in a %dx%d cell: %.1f%% of its height framed as a body (model bounds), %.1f%% framed by headBounds\n", kW,
                kH, 100.0 * body.height() / kH, 100.0 * head.height() / kH);
    EXPECT_LT(body.height(), 0.2 * kH) << "the test can tell: the whole body makes the head small";
    EXPECT_GE(head.height(), 0.4 * kH);
    EXPECT_GT(head.top, 0) << "the whole head is in the cell";
    EXPECT_LT(head.bottom, kH - 1);
    // The LOD follows the head's size too, not the body's.
    EXPECT_GE(headPixelHeight(m, cellCamera(m.headBounds), kH), 0.8f * float(head.height()));
}

TEST(HeadFraming, HeadRotationMovesOnlyHeadAndNeckVertices) {
    TempDir dir;
    const HeadModel m = loadHeadModel(avatarPath(dir));
    const PoseMatrices rest = computePose(m, glm::vec3(0.0f));
    const glm::vec3 turn(0.3f, 0.5f, -0.2f);
    const PoseMatrices moved = computePose(m, turn);
    int node = -1;
    for (std::size_t n = 0; n < m.nodes.size(); ++n)
        if (m.nodes[n].mesh >= 0) node = int(n);
    ASSERT_GE(node, 0);
    std::map<std::string, float> largest;  // per main joint, the largest move
    for (std::size_t p = 0; p < m.meshes[m.nodes[node].mesh].primitives.size(); ++p)
        for (uint32_t v = 0; v < m.meshes[m.nodes[node].mesh].primitives[p].positions.size(); ++v) {
            const float d = glm::length(posedVertex(m, moved, {turn, 0.0f}, node, int(p), v) - posedVertex(m, rest, {}, node, int(p), v));
            float& l = largest[mainJoint(m, node, int(p), v)];
            l = std::max(l, d);
        }
    for (const char* still : {"Hips", "Spine", "LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg"}) {
        ASSERT_TRUE(largest.count(still)) << still;
        EXPECT_LT(largest[still], 1e-5f) << still << " moved with the head";
    }
    EXPECT_GT(largest["Head"], 0.05f);
    EXPECT_GT(largest["Neck"], 0.01f) << "the top of the neck bends with the head";
    EXPECT_LT(largest["Neck"], largest["Head"]);
}

TEST(HeadFraming, AvatarsJawFollowsTheAudioEnergy) {
    TempDir dir;
    const HeadModel m = loadHeadModel(avatarPath(dir));
    EXPECT_EQ(jawDescription(m), "jaw: morph target 'jawOpen'");
    // 1 s of silence, then 1 s of a loud voiced tone.
    Signal audio;
    audio.rate = 16000;
    for (int i = 0; i < 2 * audio.rate; ++i)
        audio.samples.push_back(i < audio.rate ? 0.0f : float(0.5 * std::sin(2 * M_PI * 180.0 * i / audio.rate)));
    const std::vector<float> jaw = jawFromAudio(audio, 25.0, 50);
    EXPECT_EQ(jaw[10], 0.0f);
    EXPECT_GT(jaw[40], 0.5f);

    // The chin (the lowest front vertex of the head) drops with the loud frame only.
    const PoseMatrices rest = computePose(m, glm::vec3(0.0f));
    const int node = 0;
    const Primitive& head = m.meshes[m.nodes[node].mesh].primitives[0];
    uint32_t chin = 0;
    for (uint32_t v = 0; v < head.positions.size(); ++v)
        if (head.positions[v].z > 0.05f && head.positions[v].y < head.positions[chin].y) chin = v;
    const float quiet = posedVertex(m, rest, {{}, jaw[10]}, node, 0, chin).y, loud = posedVertex(m, rest, {{}, jaw[40]}, node, 0, chin).y;
    EXPECT_EQ(quiet, posedVertex(m, rest, {}, node, 0, chin).y);
    EXPECT_LT(loud, quiet - 0.015f);

    OsMesaContext gl;
    const Camera cam = cellCamera(m.headBounds);
    EXPECT_GT(compareImages(renderCell(m, cam, {{}, jaw[10]}), renderCell(m, cam, {{}, jaw[40]})).fractionOver, 0.002)
        << "the open jaw shows";
}

// A rigid scan without skeleton or jaw: framed by the top of the mesh, turned about its neck,
// and the pose's jawOpen changes nothing.
TEST(HeadFraming, RigidMeshWithoutJawGetsNoneAndIsFramedByItsTop) {
    TempDir dir;
    const HeadModel m = loadHeadModel(avatarPath(dir, {.skinned = false, .jawMorph = false}));
    EXPECT_EQ(m.headNode, -1);
    EXPECT_EQ(m.jawMorph, "");
    EXPECT_NE(jawDescription(m).find("jaw: none"), std::string::npos) << jawDescription(m);
    // The top 1.25 depths (the torso's 0.22 m): the head, not the shoulders.
    EXPECT_NEAR(m.headBounds.max.y, kAvatarHeadCentreY + 0.5f * kAvatarHeadHeight, 1e-4f);
    EXPECT_GE(m.headBounds.min.y, m.headBounds.max.y - 1.25f * 0.22f - 1e-4f);
    EXPECT_LE(m.headBounds.min.y, kAvatarHeadCentreY - 0.5f * kAvatarHeadHeight + 1e-4f) << "the chin is in";
    EXPECT_GT(m.pivot.y, m.headBounds.min.y);
    EXPECT_LT(m.pivot.y, kAvatarHeadCentreY) << "the statue turns about its neck, not its chest";

    OsMesaContext gl;
    const Camera cam = cellCamera(m.headBounds);
    const std::vector<uint8_t> closed = renderCell(m, cam, {{}, 0.0f});
    EXPECT_GE(skinRows(closed).height(), 0.4 * kH);
    EXPECT_TRUE(closed == renderCell(m, cam, {{}, 1.0f})) << "a jaw-less mesh is drawn the same whatever jawOpen";
}

TEST(HeadFraming, HeadNodeAndPivotOptionsStillOverride) {
    TempDir dir;
    LoadOptions spine;
    spine.headNodeName = "Spine";  // turn (and so frame) the whole upper body
    const HeadModel upper = loadHeadModel(avatarPath(dir), spine);
    EXPECT_EQ(upper.nodes[upper.headNode].name, "Spine");
    EXPECT_GT(upper.headBounds.size().x, 1.5f) << "the arms hang from the spine";
    EXPECT_NEAR(upper.headBounds.min.y, 1.08f, 1e-4f);

    LoadOptions pivot;
    pivot.hasPivot = true;
    pivot.pivot = {0, 1.0f, 0};
    const HeadModel statue = loadHeadModel(avatarPath(dir, {.skinned = false, .jawMorph = false}), pivot);
    EXPECT_EQ(statue.pivot, glm::vec3(0, 1.0f, 0));
}

// Pan shifts the picture by image heights at any zoom and orbit; none leaves the camera as it was.
TEST(HeadFraming, PanMovesTheHeadAcrossTheImage) {
    const HeadModel m = loadHeadModel(fallbackHeadPath());
    const glm::vec3 c = m.headBounds.centre();
    for (float zoom : {1.0f, 2.5f})
        for (float yaw : {0.0f, 0.6f}) {
            const glm::vec2 at = projectToPixels(cellCamera(m.headBounds, yaw, 0.2f, zoom), c, kW, kH);
            const glm::vec2 panned = projectToPixels(cellCamera(m.headBounds, yaw, 0.2f, zoom, {0.1f, -0.05f}), c, kW, kH);
            EXPECT_NEAR(at.x, kW / 2.0f, 0.01f);
            EXPECT_NEAR(panned.x - at.x, 0.1f * kH, 0.05f) << "zoom " << zoom << " yaw " << yaw;
            EXPECT_NEAR(panned.y - at.y, 0.05f * kH, 0.05f) << "pixel y grows downwards";
        }
    const Camera plain = frameHead(m.headBounds, 1.5f), zero = frameHead(m.headBounds, 1.5f, 0, 0, 1, glm::vec2(0.0f));
    EXPECT_TRUE(plain.view == zero.view && plain.projection == zero.projection);
}

// A jaw bone: found by the name Jaw when no morph target opens the mouth, or named with
// jawJoint (which wins over a morph target); it turns the chin down and leaves the skull.
TEST(HeadFraming, AJawBoneOpensTheMouthByTurning) {
    TempDir dir;
    const HeadModel bone = loadHeadModel(avatarPath(dir, {.jawMorph = false, .jawBone = true}));
    EXPECT_EQ(jawDescription(bone), "jaw: joint 'Jaw'");
    const Primitive& head = bone.meshes[0].primitives[0];
    uint32_t chin = 0, crown = 0;
    for (uint32_t v = 0; v < head.positions.size(); ++v) {
        if (head.positions[v].z > 0.05f && head.positions[v].y < head.positions[chin].y) chin = v;
        if (head.positions[v].y > head.positions[crown].y) crown = v;
    }
    for (const glm::vec3 turn : {glm::vec3(0.0f), glm::vec3(0.1f, 0.4f, 0.0f)}) {
        const PoseMatrices shut = computePose(bone, turn), open = computePose(bone, turn, 1.0f);
        const glm::vec3 closedChin = posedVertex(bone, shut, {}, 0, 0, chin), openChin = posedVertex(bone, open, {}, 0, 0, chin);
        // Down in the head's own frame: the chin drops by more than a centimetre.
        const glm::vec3 drop = glm::inverse(glm::mat3(rotationFromRotvec(turn))) * (openChin - closedChin);
        EXPECT_LT(drop.y, -0.01f) << "turn " << turn.y;
        EXPECT_LT(glm::length(posedVertex(bone, open, {}, 0, 0, crown) - posedVertex(bone, shut, {}, 0, 0, crown)), 1e-6f);
    }

    const std::string both = avatarPath(dir, {.jawMorph = true, .jawBone = true});
    EXPECT_EQ(jawDescription(loadHeadModel(both)), "jaw: morph target 'jawOpen'");  // a morph target first
    LoadOptions joint;
    joint.jawJoint = "JAW";
    const HeadModel chosen = loadHeadModel(both, joint);
    EXPECT_EQ(jawDescription(chosen), "jaw: joint 'Jaw'");
    EXPECT_EQ(chosen.meshes[0].jawOpenTarget, -1) << "the mouth would open twice";
    joint.jawJoint = "chin";
    EXPECT_NE(inputErrorOf([&] { loadHeadModel(both, joint); }).find("no node named 'chin' for the jaw (--jaw-joint); the nodes are: Avatar, Hips"),
              std::string::npos);
}

// A live stream's jaw: its per-frame energy (streaming.h) mapped against the take's loud level
// is the offline jaw, value for value.
TEST(HeadFraming, StreamedEnergyGivesTheOfflineJaw) {
    Signal audio;
    audio.rate = 48000;
    for (int i = 0; i < 2 * audio.rate; ++i)
        audio.samples.push_back(float(0.4 * std::sin(2 * M_PI * 170.0 * i / audio.rate) * std::max(0.0, std::sin(2 * M_PI * 1.5 * i / audio.rate))));
    const SpeechAudio speech{audio, resample(audio, kAnalysisRate), ""};
    const long frames = frameCount(speech.analysis.samples.size());
    const std::vector<float> offline = jawFromAudio(speech.analysis, kFrameRate, frames);
    const ModelSet none;  // energy only
    MotionStream stream(none, audio.rate, StreamOptions{.systems = {}});
    std::vector<StreamFrame> live = stream.push(audio.samples.data(), audio.samples.size());
    for (auto& f : stream.flush()) live.push_back(f);
    ASSERT_EQ(long(live.size()), frames);
    std::vector<double> db;
    for (const StreamFrame& f : live) db.push_back(f.energyDb);
    const double loud = jawLoudDb(db);
    for (long t = 0; t < frames; ++t) ASSERT_EQ(jawFromEnergy(db[std::size_t(t)], loud), offline[std::size_t(t)]) << t;
    EXPECT_GT(*std::max_element(offline.begin(), offline.end()), 0.5f);
}
