// A head in memory, ready to pose and draw: glTF 2.0 (.glb, or .gltf with external buffers and
// images) read through tinygltf into plain arrays, with no OpenGL here so tests and tools can
// pose it on the CPU.
//
//   HeadModel head = loadHeadModel("ict_head_skinned.glb");        // InputError on bad files
//   HeadModel lod = simplifyHead(head, 0.25f);                      // a quarter of the triangles
//   HeadPose pose{.rotvec = {0, 0.35, 0}, .jawOpen = 0.4f};          // 20 degrees of yaw
//   PoseMatrices m = computePose(head, pose.rotvec);                 // node and joint matrices
//   glm::vec3 p = posedVertex(head, m, pose, mesh, primitive, vertex);  // the GPU's answer, on CPU
//   Camera cam = frameHead(head.headBounds, 16.0f / 9.0f);           // front view of the head
//
// The head-motion convention (the project's rotation vectors, axis * angle in radians): the
// vector is expressed in the model's own frame, which glTF fixes as +Y up, +Z out of the face,
// +X towards the head's left (the viewer's right in the front view). It rotates the head node
// (and everything below it) about the head node's rest position, the neck pivot:
//   x = pitch: positive nods DOWN (the nose moves towards -Y),
//   y = yaw:   positive turns the face towards the head's LEFT (+X, the viewer's right),
//   z = roll:  positive tilts the top of the head towards the head's RIGHT shoulder (-X),
// i.e. the right-hand rule about each axis. BVH takes (Y-up, facing +Z) use the same frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace headmotion::render {

struct MorphTarget {
    std::vector<glm::vec3> positionDelta;  // one per vertex
    std::vector<glm::vec3> normalDelta;    // one per vertex (zeros when the file has none)
};

struct Primitive {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;       // computed (area-weighted) when the file has none
    std::vector<glm::vec2> uvs;           // empty when the file has none
    std::vector<glm::u16vec4> joints;     // empty for an unskinned primitive
    std::vector<glm::vec4> weights;       // normalised to sum 1
    std::vector<uint32_t> indices;        // triangles
    std::vector<MorphTarget> targets;
    int material = -1;                    // -1: the glTF default material
};

struct Mesh {
    std::string name;
    std::vector<Primitive> primitives;
    std::vector<std::string> targetNames;  // from extras.targetNames, may be empty
    std::vector<float> defaultWeights;     // one per target
    int jawOpenTarget = -1;                // the target that opens the mouth (LoadOptions::jawMorph), -1: none
    std::vector<int> blinkTargets;         // the targets that close the eyelids (names with "blink")
};

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;  // top row first
};

struct Material {
    glm::vec4 baseColor{1.0f};   // linear
    int baseColorImage = -1;     // index into HeadModel::images, sRGB
    float metallic = 1.0f, roughness = 1.0f;
    bool doubleSided = false;
    std::string name;            // as in the file
};

struct Node {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    glm::mat4 local{1.0f};
    int mesh = -1, skin = -1;
};

struct Skin {
    std::vector<int> joints;              // node indices
    std::vector<glm::mat4> inverseBind;   // one per joint
};

struct Bounds {
    glm::vec3 min{0.0f}, max{0.0f};
    glm::vec3 centre() const { return (min + max) * 0.5f; }
    glm::vec3 size() const { return max - min; }
};

struct HeadModel {
    std::string path;
    std::vector<Node> nodes;
    std::vector<int> roots;               // the scene's root nodes
    std::vector<Mesh> meshes;
    std::vector<Skin> skins;
    std::vector<Material> materials;
    std::vector<Image> images;
    // The node the head rotation applies to; -1 rotates the whole model rigidly about `pivot`.
    int headNode = -1;
    glm::vec3 pivot{0.0f};                // model space, rest pose
    Bounds bounds;                        // of every posed vertex at rest, model space
    Bounds headBounds;                    // what the camera frames: computeHeadBounds at load
    std::string jawMorph;                 // the jaw's morph target as named in the file; empty: none
    int jawNode = -1;                     // a jaw bone (LoadOptions::jawJoint), -1: none
    glm::vec3 jawAxis{1.0f, 0.0f, 0.0f};  // the model's left-right axis in jawNode's own frame at rest
    std::vector<std::string> blinkMorphs; // the eyelids' morph targets as named; empty: no blinks
    std::size_t triangleCount() const;
};

// The morph target names that open a mouth, tried in this order (case-insensitive): ARKit's,
// common viseme and character-creator names.
extern const char* const kJawMorphNames[4];

// How far a jaw bone turns at jawOpen = 1: 0.3 rad (17 degrees) about the model's left-right
// axis through the bone, chin down; about what a wide-open "aa" takes.
constexpr float kJawJointRadians = 0.3f;

// One line on how the jaw moves, for a command's log: "jaw: morph target 'jawOpen'", "jaw: joint
// 'Jaw'" or "jaw: none (no morph target jawOpen, mouthOpen, viseme_aa or MouthOpen ...): the
// mouth stays closed".
std::string jawDescription(const HeadModel& model);

// The same for the eyelids: "blink: morph targets 'eyeBlink_L', 'eyeBlink_R'" or "blink: none
// (no morph target named *blink*): the eyes stay open". Every target whose name contains
// "blink" (any case) closes the lids: ARKit's eyeBlink_L/R, eyeBlinkLeft, Blink, ...
std::string blinkDescription(const HeadModel& model);

struct LoadOptions {
    std::string headNodeName;       // empty: the first node named Head, else Neck (case-insensitive)
    std::string jawMorph;           // empty: the first of kJawMorphNames any mesh has; else this
                                    // name (case-insensitive), an InputError when no mesh has it
    std::string jawJoint;           // a node that opens the mouth by turning (kJawJointRadians);
                                    // InputError when there is none. Empty: a node named Jaw
                                    // (or "rig:Jaw") opens it when no morph target does.
    bool hasPivot = false;          // for a model without a head node: rotate about this point
    glm::vec3 pivot{0.0f};
};

// Reads a .glb or .gltf. InputError "<file>: <what>" for a missing/truncated/invalid file, a
// missing buffer or image, an accessor outside its buffer, or a required extension this loader
// does not implement (named in the message, e.g. KHR_draco_mesh_compression).
HeadModel loadHeadModel(const std::string& path, const LoadOptions& options = {});

// A level of detail: every primitive simplified with meshoptimizer towards `triangleRatio` of
// its triangles (0 < ratio <= 1), vertices compacted, skins and morphs kept. With
// `mouthInteriorRatio` > 0, the primitives of the mouth's inside (isMouthInterior) use that
// ratio instead: they hide behind the lips unless the jaw opens, yet cost llvmpipe as much a
// triangle as the face (the ICT head's teeth and gums are 30% of its triangles).
HeadModel simplifyHead(const HeadModel& model, float triangleRatio, float mouthInteriorRatio = -1.0f);

// Whether `material` (an index into model.materials) is teeth, gums or tongue, by its name.
bool isMouthInterior(const HeadModel& model, int material);

// Whether `material` is the white of an eye, by its name ("sclera", or "eye" without "lash",
// "brow", "lid", "iris", "pupil", "cornea" or "socket"): the renderer paints an iris and a
// pupil on it (eyeShape), so a head whose eyes are bare white balls still looks at the camera.
bool isEyeWhite(const HeadModel& model, int material);
// Whether `material` is an iris, by its name ("iris"): its colour is the painted iris's.
bool isIris(const HeadModel& model, int material);

// Where the eye of an eye-white primitive is, in the primitive's own (unskinned) space: its
// centre(s) and radius from the rest positions' bounds. One primitive may hold both eyes (a box
// more than 1.6 times as wide as tall): then `centre[0]` is the one at lower x, and the shader
// uses the nearer centre. The iris looks along +Z, the glTF front.
struct EyeShape {
    glm::vec3 centre[2]{glm::vec3(0.0f), glm::vec3(0.0f)};
    float radius = 0.0f;
};
EyeShape eyeShape(const Primitive& primitive);

// The triangle ratio for a head whose rest bounds project `pixelHeight` pixels tall (see
// headPixelHeight in compose.h): the full mesh from `fullDetailPixels` up, below that in
// proportion to the head's pixel area (about 4 px^2 a triangle for the 49k-triangle ICT head,
// whose simplified face looks the same down to that), never under `minRatio`. A 2x2 grid at
// 1280x720 gets about 0.25, a single head at 720p the full mesh.
float lodRatioForHeight(float pixelHeight, float fullDetailPixels = 580.0f, float minRatio = 0.1f);

struct HeadPose {
    glm::vec3 rotvec{0.0f};   // the head rotation (already multiplied by any gain)
    float jawOpen = 0.0f;     // weight of the jawOpen morph target, 0..1
    float blink = 0.0f;       // weight of the blink targets, 0 open .. 1 closed (BlinkSchedule)
};

// The weight of morph target `target` of `mesh` under `pose`: jawOpen and blink from the pose,
// the mesh's default weights for the others. The renderer and posedVertex both use it.
float morphWeight(const Mesh& mesh, int target, const HeadPose& pose);

struct PoseMatrices {
    std::vector<glm::mat4> nodeGlobal;             // per node
    std::vector<std::vector<glm::mat4>> joints;    // per skin: global(joint) * inverseBind
};

// Model-space transforms with the head rotated by `rotvec` (see the convention above) and a
// jaw bone, if the model has one, opened by `jawOpen` (0..1).
PoseMatrices computePose(const HeadModel& model, const glm::vec3& rotvec, float jawOpen = 0.0f);

// The model-space position of one vertex of the mesh drawn by node `node` under `pose`, with
// the morph weights (jawOpen from the pose, the mesh's defaults otherwise) and skinning the
// shader applies: the CPU reference for tests.
glm::vec3 posedVertex(const HeadModel& model, const PoseMatrices& matrices, const HeadPose& pose,
                      int node, int primitive, uint32_t vertex);

// Rotation matrix of a rotation vector (axis * angle, radians).
glm::mat4 rotationFromRotvec(const glm::vec3& rotvec);

struct Camera {
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};
    glm::vec3 eye{0.0f};
};

// A perspective camera in front of the head (+Z), looking at the centre of `bounds`, far
// enough that the box (plus a margin for the motion) fits an image of this aspect (w / h).
// orbitYaw/orbitPitch (radians) turn the camera about the centre, zoom > 1 moves it closer,
// `pan` moves the picture (x right, y up) in image heights: (0.1, 0) puts the centre a tenth
// of the image's height right of the middle, at any zoom.
Camera frameHead(const Bounds& bounds, float aspect, float orbitYaw = 0.0f, float orbitPitch = 0.0f,
                 float zoom = 1.0f, glm::vec2 pan = glm::vec2(0.0f));

// The head's part of the model at rest, what every camera frames (HeadModel::headBounds), so a
// full-body avatar shows its head as large as a bare head does:
//   skinned: the vertices whose joint weights lie mostly (>= 0.5) on the head node, the joints
//     under it, and its parent when that is a neck (by name), i.e. the head and neck;
//   a node hierarchy without skin: the meshes of those nodes;
//   neither (a rigid bust, or nothing found): the vertices within 1.25 x the mesh's depth
//     (its z extent) of its top; the whole mesh when that band is taller than it, or shorter
//     than a tenth of its height (a flat card has no head shape to find).
// A model that is all head and neck (the ICT and fallback heads) gives its whole bounds.
Bounds computeHeadBounds(const HeadModel& model);

// Where the model-space point lands in pixels (x right, y down) in a w x h image.
glm::vec2 projectToPixels(const Camera& camera, const glm::vec3& point, int width, int height);

}  // namespace headmotion::render
