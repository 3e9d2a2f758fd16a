// The full-body test avatar (test_support.h): written as a .glb by hand, like
// app/render/make_fallback_head.cpp, so no binary is committed and the tests know every vertex.
// Metres, +Y up, facing +Z, its left towards +X. Each part is a box or an ellipsoid skinned
// wholly to one joint, except the top of the neck, shared half and half by Neck and Head as a
// skinned neck bends.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace headmotion::test {
namespace {

struct V3 {
    float x, y, z;
};

// One primitive's arrays.
struct Part {
    std::vector<V3> positions, normals, jawDelta;
    std::vector<uint8_t> joints;   // 4 per vertex
    std::vector<float> weights;    // 4 per vertex
    std::vector<uint16_t> indices;

    void vertex(V3 p, V3 n, int joint, int second = -1, float secondWeight = 0.0f) {
        positions.push_back(p);
        normals.push_back(n);
        jawDelta.push_back({0, 0, 0});
        joints.insert(joints.end(), {uint8_t(joint), uint8_t(second < 0 ? 0 : second), 0, 0});
        weights.insert(weights.end(), {1.0f - secondWeight, second < 0 ? 0.0f : secondWeight, 0, 0});
    }

    // An axis-aligned box, flat-shaded (4 vertices a face). With `topJoint`, the vertices of
    // its top go half to that joint.
    void box(V3 lo, V3 hi, int joint, int topJoint = -1) {
        const float c[2][3] = {{lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z}};
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                V3 n{0, 0, 0};
                (&n.x)[axis] = side ? 1.0f : -1.0f;
                const uint16_t base = uint16_t(positions.size());
                for (int k = 0; k < 4; ++k) {
                    const int a = (k == 1 || k == 2), b = (k >= 2);
                    float p[3];
                    p[axis] = c[side][axis];
                    p[u] = c[a][u];
                    p[v] = c[b][v];
                    const bool top = p[1] == hi.y;
                    vertex({p[0], p[1], p[2]}, n, joint, top ? topJoint : -1, top && topJoint >= 0 ? 0.5f : 0.0f);
                }
                // Counter-clockwise seen from outside: (u, v, n) is right-handed for side 1.
                if (side) indices.insert(indices.end(), {base, uint16_t(base + 1), uint16_t(base + 2), base, uint16_t(base + 2), uint16_t(base + 3)});
                else indices.insert(indices.end(), {base, uint16_t(base + 2), uint16_t(base + 1), base, uint16_t(base + 3), uint16_t(base + 2)});
            }
    }

    // An ellipsoid (UV sphere, poles on Y).
    void ellipsoid(V3 centre, V3 radius, int joint, int stacks = 16, int slices = 24) {
        const uint16_t base = uint16_t(positions.size());
        for (int i = 0; i <= stacks; ++i) {
            const double phi = M_PI * i / stacks;  // 0 at the top
            for (int j = 0; j <= slices; ++j) {
                const double theta = 2 * M_PI * j / slices;
                const V3 unit{float(std::sin(phi) * std::sin(theta)), float(std::cos(phi)), float(std::sin(phi) * std::cos(theta))};
                V3 n{unit.x / radius.x, unit.y / radius.y, unit.z / radius.z};
                const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
                vertex({centre.x + radius.x * unit.x, centre.y + radius.y * unit.y, centre.z + radius.z * unit.z}, {n.x / len, n.y / len, n.z / len},
                       joint);
            }
        }
        for (int i = 0; i < stacks; ++i)
            for (int j = 0; j < slices; ++j) {
                const uint16_t a = uint16_t(base + i * (slices + 1) + j), b = uint16_t(a + slices + 1);
                indices.insert(indices.end(), {a, b, uint16_t(a + 1), uint16_t(a + 1), b, uint16_t(b + 1)});
            }
    }
};

// The glTF's binary chunk and the JSON describing it, built together.
struct Writer {
    std::string bin;
    std::ostringstream views, accessors;
    int count = 0;

    int add(const void* data, std::size_t bytes, int componentType, int elements, const char* type, int target, const std::string& extra = "") {
        while (bin.size() % 4) bin += '\0';
        if (count) views << ",", accessors << ",";
        views << "{\"buffer\":0,\"byteOffset\":" << bin.size() << ",\"byteLength\":" << bytes;
        if (target) views << ",\"target\":" << target;
        views << "}";
        bin.append(static_cast<const char*>(data), bytes);
        accessors << "{\"bufferView\":" << count << ",\"componentType\":" << componentType << ",\"count\":" << elements << ",\"type\":\"" << type
                  << "\"" << extra << "}";
        return count++;
    }

    int positions(const std::vector<V3>& p) {  // with the min and max the spec asks of POSITION
        V3 lo = p[0], hi = p[0];
        for (const V3& q : p) {
            lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
            hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
        }
        std::ostringstream mm;
        mm.precision(9);
        mm << ",\"min\":[" << lo.x << "," << lo.y << "," << lo.z << "],\"max\":[" << hi.x << "," << hi.y << "," << hi.z << "]";
        return add(p.data(), p.size() * sizeof(V3), 5126, int(p.size()), "VEC3", 34962, mm.str());
    }

    // A primitive's JSON: attributes, indices, material, and the jaw target when `morph`.
    std::string primitive(const Part& part, int material, bool skinned, bool morph) {
        std::ostringstream s;
        s << "{\"attributes\":{\"POSITION\":" << positions(part.positions)
          << ",\"NORMAL\":" << add(part.normals.data(), part.normals.size() * sizeof(V3), 5126, int(part.normals.size()), "VEC3", 34962);
        if (skinned)
            s << ",\"JOINTS_0\":" << add(part.joints.data(), part.joints.size(), 5121, int(part.positions.size()), "VEC4", 34962)
              << ",\"WEIGHTS_0\":" << add(part.weights.data(), part.weights.size() * sizeof(float), 5126, int(part.positions.size()), "VEC4", 34962);
        s << "},\"indices\":" << add(part.indices.data(), part.indices.size() * 2, 5123, int(part.indices.size()), "SCALAR", 34963)
          << ",\"material\":" << material;
        if (morph) s << ",\"targets\":[{\"POSITION\":" << positions(part.jawDelta) << "}]";
        return s.str() + "}";
    }
};

// Joints: index in the skin, name, parent (skin index, -1: root), world position at rest.
struct Joint {
    const char* name;
    int parent;
    V3 at;
};
const Joint kJoints[] = {
    {"Hips", -1, {0, 1.0f, 0}},          {"Spine", 0, {0, 1.1f, 0}},         {"Neck", 1, {0, 1.45f, 0}},
    {"Head", 2, {0, 1.55f, 0}},           {"LeftArm", 1, {0.18f, 1.4f, 0}},   {"RightArm", 1, {-0.18f, 1.4f, 0}},
    {"LeftUpLeg", 0, {0.1f, 0.92f, 0}},  {"RightUpLeg", 0, {-0.1f, 0.92f, 0}}, {"Jaw", 3, {0, 1.65f, -0.03f}},
};
constexpr int kHips = 0, kSpine = 1, kNeck = 2, kHead = 3, kLeftArm = 4, kRightArm = 5, kLeftLeg = 6, kRightLeg = 7, kJaw = 8;

}  // namespace

void writeTestAvatar(const std::string& path, const TestAvatarOptions& options) {
    // The head: skin-coloured, its jaw opening by lowering the front below the mouth line.
    Part head;
    const V3 centre{0, kAvatarHeadCentreY, 0.01f}, radius{0.08f, 0.5f * kAvatarHeadHeight, 0.1f};
    head.ellipsoid(centre, radius, kHead);
    for (std::size_t v = 0; v < head.positions.size(); ++v) {
        const V3& p = head.positions[v];
        const float below = (centre.y - 0.02f - p.y) / 0.05f;
        if (p.z > 0.0f && below > 0.0f) {
            head.jawDelta[v] = {0, -0.035f * std::min(below, 1.0f), 0.0f};
            if (options.jawBone) {  // the same region, skinned to the jaw in proportion
                const float w = std::min(below, 1.0f);
                head.joints[v * 4] = kJaw;
                head.joints[v * 4 + 1] = kHead;
                head.weights[v * 4] = w;
                head.weights[v * 4 + 1] = 1.0f - w;
            }
        }
    }
    // The rest: blue clothes, neck included, so the head's pixels are the skin-coloured ones.
    Part body;
    body.box({-0.05f, 1.45f, -0.05f}, {0.05f, 1.56f, 0.05f}, kNeck, kHead);
    body.box({-0.18f, 1.08f, -0.11f}, {0.18f, 1.45f, 0.11f}, kSpine);
    body.box({-0.17f, 0.88f, -0.1f}, {0.17f, 1.08f, 0.1f}, kHips);
    body.box({0.18f, 1.36f, -0.04f}, {0.8f, 1.44f, 0.04f}, kLeftArm);
    body.box({-0.8f, 1.36f, -0.04f}, {-0.18f, 1.44f, 0.04f}, kRightArm);
    body.box({0.04f, 0.0f, -0.07f}, {0.16f, 0.92f, 0.07f}, kLeftLeg);
    body.box({-0.16f, 0.0f, -0.07f}, {-0.04f, 0.92f, 0.07f}, kRightLeg);

    Writer w;
    const bool skinned = options.skinned, morph = options.jawMorph;
    const std::size_t joints = options.jawBone && skinned ? std::size(kJoints) : std::size(kJoints) - 1;
    const std::string prims = w.primitive(head, 0, skinned, morph) + "," + w.primitive(body, 1, skinned, morph);
    std::ostringstream json;
    json.precision(9);
    json << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"headmotion tests/support/test_avatar.cpp\"},\"scene\":0,";
    if (skinned) {
        // Inverse bind matrices: the joints are translations only, so each is the opposite one.
        std::vector<float> ibm;
        for (std::size_t j = 0; j < joints; ++j)
            ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -kJoints[j].at.x, -kJoints[j].at.y, -kJoints[j].at.z, 1});
        const int ibmAccessor = w.add(ibm.data(), ibm.size() * sizeof(float), 5126, int(joints), "MAT4", 0);
        json << "\"scenes\":[{\"nodes\":[0,1]}],\"nodes\":[{\"name\":\"Avatar\",\"mesh\":0,\"skin\":0}";
        for (std::size_t j = 0; j < joints; ++j) {
            const Joint& joint = kJoints[j];
            const V3 from = joint.parent < 0 ? V3{0, 0, 0} : kJoints[joint.parent].at;
            json << ",{\"name\":\"" << joint.name << "\",\"translation\":[" << joint.at.x - from.x << "," << joint.at.y - from.y << ","
                 << joint.at.z - from.z << "]";
            std::string children;
            for (std::size_t c = 0; c < joints; ++c)
                if (kJoints[c].parent == int(j)) children += (children.empty() ? "" : ",") + std::to_string(c + 1);
            if (!children.empty()) json << ",\"children\":[" << children << "]";
            json << "}";
        }
        std::string list;
        for (std::size_t j = 0; j < joints; ++j) list += (j ? "," : "") + std::to_string(j + 1);
        json << "],\"skins\":[{\"joints\":[" << list << "],\"skeleton\":1,\"inverseBindMatrices\":" << ibmAccessor << "}],";
    } else {
        json << "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"name\":\"Statue\",\"mesh\":0}],";
    }
    json << "\"meshes\":[{\"name\":\"Avatar\",";
    if (morph) json << "\"weights\":[0],\"extras\":{\"targetNames\":[\"jawOpen\"]},";
    json << "\"primitives\":[" << prims << "]}],"
         << "\"materials\":[{\"name\":\"Skin\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.8,0.45,0.35,1],\"metallicFactor\":0,\"roughnessFactor\":0.7}},"
         << "{\"name\":\"Clothes\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.12,0.2,0.6,1],\"metallicFactor\":0,\"roughnessFactor\":0.9}}],"
         << "\"bufferViews\":[" << w.views.str() << "],\"accessors\":[" << w.accessors.str() << "],"
         << "\"buffers\":[{\"byteLength\":" << ((w.bin.size() + 3) / 4 * 4) << "}]}";

    std::string text = json.str();
    while (text.size() % 4) text += ' ';
    std::string bin = w.bin;
    while (bin.size() % 4) bin += '\0';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    const uint32_t total = uint32_t(12 + 8 + text.size() + 8 + bin.size());
    writeFile(path, "glTF" + u32(2) + u32(total) + u32(uint32_t(text.size())) + "JSON" + text + u32(uint32_t(bin.size())) +
                        std::string("BIN\0", 4) + bin);
}

}  // namespace headmotion::test
