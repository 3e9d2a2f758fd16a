// glTF -> HeadModel. tinygltf parses; everything it hands over is bounds-checked here before
// use, because a glTF file is untrusted input (accessor offsets, joint indices, counts).
#include "head_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include "headmotion/error.h"
#include "headmotion/table.h"

namespace headmotion::render {
namespace {

namespace fs = std::filesystem;

// Extensions whose meaning this loader implements when a file requires them.
const std::vector<std::string> kSupportedRequired = {"KHR_mesh_quantization"};
constexpr std::size_t kMaxElements = std::size_t(1) << 26;  // far beyond any head

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string oneLine(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    std::string out;
    for (char c : s) {
        if (c == '\n') out += "; ";
        else if (c != '\r') out += c;
    }
    return out;
}

uint32_t readU32(const std::string& bytes, std::size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
}

// The JSON text of a .glb or .gltf, with the container checked first so a truncated .glb gets
// a message that says so (tinygltf's is vaguer).
std::string jsonOf(const std::string& path, const std::string& bytes, bool& binary) {
    binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
    if (!binary) return bytes;
    if (bytes.size() < 20) failInput(path, "", "truncated .glb: " + std::to_string(bytes.size()) + " bytes, shorter than its header");
    const uint32_t version = readU32(bytes, 4), length = readU32(bytes, 8);
    if (version != 2) failInput(path, "", "glTF binary version " + std::to_string(version) + ", only 2 is supported");
    if (length > bytes.size())
        failInput(path, "", "truncated .glb: header says " + std::to_string(length) + " bytes, the file has " + std::to_string(bytes.size()));
    const uint32_t jsonLength = readU32(bytes, 12), jsonType = readU32(bytes, 16);
    if (jsonType != 0x4E4F534A) failInput(path, "byte 16", "first .glb chunk is not JSON");
    if (std::size_t(jsonLength) + 20 > length) failInput(path, "byte 12", "JSON chunk runs past the end of the file");
    if (std::size_t(jsonLength) + 20 < length) {
        if (std::size_t(jsonLength) + 28 > length) failInput(path, "", "truncated .glb: binary chunk header cut off");
        const uint32_t binLength = readU32(bytes, 20 + jsonLength);
        if (std::size_t(binLength) + 28 + jsonLength > length) failInput(path, "", "truncated .glb: binary chunk runs past the end of the file");
    }
    return bytes.substr(20, jsonLength);
}

// The strings of the top-level "extensionsRequired" array (a small scan: the key only appears
// there by the spec).
std::vector<std::string> requiredExtensions(const std::string& json) {
    std::vector<std::string> out;
    const std::size_t key = json.find("\"extensionsRequired\"");
    if (key == std::string::npos) return out;
    std::size_t i = json.find('[', key);
    const std::size_t end = json.find(']', key);
    if (i == std::string::npos || end == std::string::npos || end < i) return out;
    while (true) {
        const std::size_t a = json.find('"', i + 1);
        if (a == std::string::npos || a > end) break;
        const std::size_t b = json.find('"', a + 1);
        if (b == std::string::npos || b > end) break;
        out.push_back(json.substr(a + 1, b - a - 1));
        i = b;
    }
    return out;
}

struct Reader {
    const tinygltf::Model& gltf;
    const std::string& path;

    int components(int type) const {
        switch (type) {
            case TINYGLTF_TYPE_SCALAR: return 1;
            case TINYGLTF_TYPE_VEC2: return 2;
            case TINYGLTF_TYPE_VEC3: return 3;
            case TINYGLTF_TYPE_VEC4: return 4;
            case TINYGLTF_TYPE_MAT4: return 16;
            default: return 0;
        }
    }

    // Accessor `index` as floats (normalised integers mapped to [0,1] / [-1,1] when normalised
    // or when asNormalised), `wantComponents` per element. Every byte read is inside its buffer.
    std::vector<float> floats(int index, int wantComponents, const std::string& what, bool integerValues = false) const {
        if (index < 0 || index >= int(gltf.accessors.size()))
            failInput(path, what, "accessor " + std::to_string(index) + " does not exist");
        const tinygltf::Accessor& a = gltf.accessors[index];
        const std::string place = what + " (accessor " + std::to_string(index) + ")";
        const int comps = components(a.type);
        if (comps != wantComponents)
            failInput(path, place, "has " + std::to_string(comps) + " components, expected " + std::to_string(wantComponents));
        if (a.sparse.isSparse) failInput(path, place, "sparse accessors are not supported");
        if (a.count > kMaxElements) failInput(path, place, "count " + std::to_string(a.count) + " is too large");
        int size = 0;
        switch (a.componentType) {
            case TINYGLTF_COMPONENT_TYPE_BYTE: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
            case TINYGLTF_COMPONENT_TYPE_SHORT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: case TINYGLTF_COMPONENT_TYPE_FLOAT: size = 4; break;
            default: failInput(path, place, "unknown component type " + std::to_string(a.componentType));
        }
        std::vector<float> out(a.count * comps, 0.0f);
        if (a.bufferView < 0) return out;  // all zeros by the spec
        if (a.bufferView >= int(gltf.bufferViews.size())) failInput(path, place, "buffer view " + std::to_string(a.bufferView) + " does not exist");
        const tinygltf::BufferView& view = gltf.bufferViews[a.bufferView];
        if (view.buffer < 0 || view.buffer >= int(gltf.buffers.size())) failInput(path, place, "buffer " + std::to_string(view.buffer) + " does not exist");
        const std::vector<unsigned char>& data = gltf.buffers[view.buffer].data;
        const std::size_t elementSize = std::size_t(size) * comps;
        const std::size_t stride = view.byteStride ? view.byteStride : elementSize;
        // MAT4 of bytes/shorts would need column padding; heads use float matrices.
        if (comps == 16 && size != 4) failInput(path, place, "matrices must be float");
        const std::size_t start = view.byteOffset + a.byteOffset;
        if (view.byteOffset + view.byteLength > data.size())
            failInput(path, place, "buffer view runs past the end of buffer " + std::to_string(view.buffer) +
                                       " (" + std::to_string(data.size()) + " bytes)");
        if (a.count > 0) {
            const std::size_t last = start + stride * (a.count - 1) + elementSize;
            if (stride < elementSize || last > view.byteOffset + view.byteLength)
                failInput(path, place, "reads past the end of its buffer view");
        }
        const bool norm = a.normalized && !integerValues;
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* p = data.data() + start + stride * i;
            for (int c = 0; c < comps; ++c) {
                float v = 0.0f;
                switch (a.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p + 4 * c, 4); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; std::memcpy(&u, p + 4 * c, 4); v = float(u); break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t u; std::memcpy(&u, p + 2 * c, 2); v = norm ? u / 65535.0f : float(u); break; }
                    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t u; std::memcpy(&u, p + 2 * c, 2); v = norm ? std::max(u / 32767.0f, -1.0f) : float(u); break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = norm ? p[c] / 255.0f : float(p[c]); break;
                    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t u = int8_t(p[c]); v = norm ? std::max(u / 127.0f, -1.0f) : float(u); break; }
                }
                if (!std::isfinite(v)) failInput(path, place, "element " + std::to_string(i) + " is not finite");
                out[i * comps + c] = v;
            }
        }
        return out;
    }

    std::vector<uint32_t> indices(int index, std::size_t vertexCount, const std::string& what) const {
        const tinygltf::Accessor& a = gltf.accessors.at(index);
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) failInput(path, what, "indices must be integers");
        const std::vector<float> f = floats(index, 1, what, true);
        std::vector<uint32_t> out(f.size());
        for (std::size_t i = 0; i < f.size(); ++i) {
            // float holds every u32 index below 2^24 exactly; kMaxElements keeps us below that.
            if (f[i] >= float(vertexCount)) failInput(path, what, "index " + std::to_string(std::size_t(f[i])) + " at position " + std::to_string(i) + " is past the " + std::to_string(vertexCount) + " vertices");
            out[i] = uint32_t(f[i]);
        }
        return out;
    }
};

template <class V>
std::vector<V> asVectors(const std::vector<float>& f) {
    constexpr int n = V::length();
    std::vector<V> out(f.size() / n);
    for (std::size_t i = 0; i < out.size(); ++i)
        for (int c = 0; c < n; ++c) out[i][c] = f[i * n + c];
    return out;
}

std::vector<glm::vec3> computeNormals(const std::vector<glm::vec3>& p, const std::vector<uint32_t>& idx) {
    std::vector<glm::vec3> n(p.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const glm::vec3 face = glm::cross(p[idx[t + 1]] - p[idx[t]], p[idx[t + 2]] - p[idx[t]]);  // area-weighted
        for (int k = 0; k < 3; ++k) n[idx[t + k]] += face;
    }
    for (auto& v : n) {
        const float len = glm::length(v);
        v = len > 0.0f ? v / len : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    return n;
}

glm::mat4 localMatrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        glm::mat4 m;
        for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(n.matrix[i]);  // column-major both
        return m;
    }
    glm::mat4 m(1.0f);
    if (n.translation.size() == 3) m = glm::translate(m, glm::vec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) {
        glm::quat q(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]), float(n.rotation[2]));
        m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (n.scale.size() == 3) m = glm::scale(m, glm::vec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
}

Primitive readPrimitive(const Reader& r, const tinygltf::Primitive& src, const std::string& where, std::size_t jointCount, bool& skinned) {
    Primitive p;
    auto attr = [&](const char* name) { auto it = src.attributes.find(name); return it == src.attributes.end() ? -1 : it->second; };
    const int pos = attr("POSITION");
    if (pos < 0) failInput(r.path, where, "primitive has no POSITION");
    p.positions = asVectors<glm::vec3>(r.floats(pos, 3, where + " POSITION"));
    const std::size_t n = p.positions.size();
    auto sameCount = [&](std::size_t count, const char* name) {
        if (count != n) failInput(r.path, where, std::string(name) + " has " + std::to_string(count) + " elements, POSITION has " + std::to_string(n));
    };
    if (src.indices >= 0) {
        p.indices = r.indices(src.indices, n, where + " indices");
    } else {
        p.indices.resize(n);
        for (std::size_t i = 0; i < n; ++i) p.indices[i] = uint32_t(i);
    }
    const int mode = src.mode < 0 ? TINYGLTF_MODE_TRIANGLES : src.mode;
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        std::vector<uint32_t> tri;
        for (std::size_t i = 2; i < p.indices.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN) tri.insert(tri.end(), {p.indices[0], p.indices[i - 1], p.indices[i]});
            else if (i % 2 == 0) tri.insert(tri.end(), {p.indices[i - 2], p.indices[i - 1], p.indices[i]});
            else tri.insert(tri.end(), {p.indices[i - 1], p.indices[i - 2], p.indices[i]});
        }
        p.indices = std::move(tri);
    } else if (mode != TINYGLTF_MODE_TRIANGLES) {
        p.indices.clear();  // points and lines: nothing a head is made of
    }
    p.indices.resize(p.indices.size() / 3 * 3);
    if (const int a = attr("NORMAL"); a >= 0) {
        p.normals = asVectors<glm::vec3>(r.floats(a, 3, where + " NORMAL"));
        sameCount(p.normals.size(), "NORMAL");
        for (auto& v : p.normals) v = glm::length(v) > 0.0f ? glm::normalize(v) : glm::vec3(0, 0, 1);
    } else {
        p.normals = computeNormals(p.positions, p.indices);
    }
    if (const int a = attr("TEXCOORD_0"); a >= 0) {
        p.uvs = asVectors<glm::vec2>(r.floats(a, 2, where + " TEXCOORD_0"));
        sameCount(p.uvs.size(), "TEXCOORD_0");
    }
    const int ja = attr("JOINTS_0"), wa = attr("WEIGHTS_0");
    if (ja >= 0 && wa >= 0 && jointCount > 0) {
        const auto j = asVectors<glm::vec4>(r.floats(ja, 4, where + " JOINTS_0", true));
        const auto w = asVectors<glm::vec4>(r.floats(wa, 4, where + " WEIGHTS_0"));
        sameCount(j.size(), "JOINTS_0");
        sameCount(w.size(), "WEIGHTS_0");
        p.joints.resize(n);
        p.weights.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            glm::vec4 wi = glm::max(w[i], glm::vec4(0.0f));
            for (int c = 0; c < 4; ++c) {
                if (wi[c] > 0.0f && j[i][c] >= float(jointCount))
                    failInput(r.path, where, "JOINTS_0 of vertex " + std::to_string(i) + " names joint " + std::to_string(int(j[i][c])) +
                                                 ", the skin has " + std::to_string(jointCount));
                p.joints[i][c] = uint16_t(std::min(j[i][c], float(jointCount - 1)));
            }
            const float sum = wi.x + wi.y + wi.z + wi.w;
            p.weights[i] = sum > 0.0f ? wi / sum : glm::vec4(1, 0, 0, 0);
        }
        skinned = true;
    }
    for (std::size_t t = 0; t < src.targets.size(); ++t) {
        MorphTarget m;
        const std::string tw = where + " target " + std::to_string(t);
        auto ta = [&](const char* name) { auto it = src.targets[t].find(name); return it == src.targets[t].end() ? -1 : it->second; };
        if (const int a = ta("POSITION"); a >= 0) {
            m.positionDelta = asVectors<glm::vec3>(r.floats(a, 3, tw + " POSITION"));
            sameCount(m.positionDelta.size(), "morph POSITION");
        } else {
            m.positionDelta.assign(n, glm::vec3(0.0f));
        }
        if (const int a = ta("NORMAL"); a >= 0) {
            m.normalDelta = asVectors<glm::vec3>(r.floats(a, 3, tw + " NORMAL"));
            sameCount(m.normalDelta.size(), "morph NORMAL");
        } else {
            m.normalDelta.assign(n, glm::vec3(0.0f));
        }
        p.targets.push_back(std::move(m));
    }
    p.material = src.material;
    return p;
}

bool isHeadName(const std::string& name, const std::string& want) {
    const std::string n = lower(name);
    if (n == want) return true;
    const std::size_t colon = n.rfind(':');  // "mixamorig:Head"
    return colon != std::string::npos && n.substr(colon + 1) == want;
}

}  // namespace

std::size_t HeadModel::triangleCount() const {
    std::size_t n = 0;
    for (const auto& m : meshes)
        for (const auto& p : m.primitives) n += p.indices.size() / 3;
    return n;
}

glm::mat4 rotationFromRotvec(const glm::vec3& rotvec) {
    const float angle = glm::length(rotvec);
    if (angle < 1e-9f) return glm::mat4(1.0f);
    return glm::rotate(glm::mat4(1.0f), angle, rotvec / angle);
}

PoseMatrices computePose(const HeadModel& model, const glm::vec3& rotvec, float jawOpen) {
    PoseMatrices out;
    out.nodeGlobal.assign(model.nodes.size(), glm::mat4(1.0f));
    const glm::mat4 turn = glm::translate(glm::mat4(1.0f), model.pivot) * rotationFromRotvec(rotvec) *
                           glm::translate(glm::mat4(1.0f), -model.pivot);
    // Iterative depth-first walk (the loader has rejected cycles).
    std::vector<std::pair<int, glm::mat4>> stack;
    for (int root : model.roots) stack.push_back({root, model.headNode < 0 ? turn : glm::mat4(1.0f)});
    while (!stack.empty()) {
        auto [node, parent] = stack.back();
        stack.pop_back();
        glm::mat4 g = parent * model.nodes[node].local;
        if (node == model.headNode) g = turn * g;
        if (node == model.jawNode && jawOpen != 0.0f) g = g * glm::rotate(glm::mat4(1.0f), jawOpen * kJawJointRadians, model.jawAxis);
        out.nodeGlobal[node] = g;
        for (int c : model.nodes[node].children) stack.push_back({c, g});
    }
    out.joints.resize(model.skins.size());
    for (std::size_t s = 0; s < model.skins.size(); ++s) {
        const Skin& skin = model.skins[s];
        out.joints[s].resize(skin.joints.size());
        for (std::size_t j = 0; j < skin.joints.size(); ++j) out.joints[s][j] = out.nodeGlobal[skin.joints[j]] * skin.inverseBind[j];
    }
    return out;
}

glm::vec3 posedVertex(const HeadModel& model, const PoseMatrices& m, const HeadPose& pose, int node, int primitive, uint32_t vertex) {
    const Node& n = model.nodes.at(node);
    const Mesh& mesh = model.meshes.at(n.mesh);
    const Primitive& p = mesh.primitives.at(primitive);
    glm::vec3 pos = p.positions.at(vertex);
    for (std::size_t t = 0; t < p.targets.size(); ++t) pos += morphWeight(mesh, int(t), pose) * p.targets[t].positionDelta[vertex];
    if (n.skin >= 0 && !p.joints.empty()) {
        glm::mat4 skinMatrix(0.0f);
        for (int c = 0; c < 4; ++c) skinMatrix += p.weights[vertex][c] * m.joints[n.skin][p.joints[vertex][c]];
        return glm::vec3(skinMatrix * glm::vec4(pos, 1.0f));
    }
    return glm::vec3(m.nodeGlobal[node] * glm::vec4(pos, 1.0f));
}

float morphWeight(const Mesh& mesh, int target, const HeadPose& pose) {
    if (target == mesh.jawOpenTarget) return pose.jawOpen;
    if (std::find(mesh.blinkTargets.begin(), mesh.blinkTargets.end(), target) != mesh.blinkTargets.end()) return pose.blink;
    return target >= 0 && target < int(mesh.defaultWeights.size()) ? mesh.defaultWeights[std::size_t(target)] : 0.0f;
}

const char* const kJawMorphNames[4] = {"jawOpen", "mouthOpen", "viseme_aa", "MouthOpen"};

namespace {

// Sets each mesh's jawOpenTarget to its target of the wanted name: `wanted`, or the first name
// of kJawMorphNames that any mesh has, so all meshes of a head open by the same target.
void chooseJawMorph(HeadModel& model, const std::string& wanted) {
    auto find = [&](const std::string& name) {
        bool any = false;
        for (Mesh& mesh : model.meshes)
            for (std::size_t t = 0; t < mesh.targetNames.size() && t < mesh.defaultWeights.size(); ++t)
                if (lower(mesh.targetNames[t]) == lower(name)) {
                    mesh.jawOpenTarget = int(t);
                    if (!any) model.jawMorph = mesh.targetNames[t];
                    any = true;
                }
        return any;
    };
    if (!wanted.empty()) {
        if (find(wanted)) return;
        std::string names;
        for (const Mesh& mesh : model.meshes)
            for (const std::string& n : mesh.targetNames) names += (names.empty() ? "" : ", ") + n;
        failInput(model.path, "", "no morph target named '" + wanted + "' (--jaw-morph); the targets are: " + (names.empty() ? "none" : names));
    }
    for (const char* name : kJawMorphNames)
        if (find(name)) return;
}

void chooseBlinkMorphs(HeadModel& model) {
    for (Mesh& mesh : model.meshes)
        for (std::size_t t = 0; t < mesh.targetNames.size() && t < mesh.defaultWeights.size(); ++t)
            if (lower(mesh.targetNames[t]).find("blink") != std::string::npos && int(t) != mesh.jawOpenTarget) {
                mesh.blinkTargets.push_back(int(t));
                if (std::find(model.blinkMorphs.begin(), model.blinkMorphs.end(), mesh.targetNames[t]) == model.blinkMorphs.end())
                    model.blinkMorphs.push_back(mesh.targetNames[t]);
            }
}

}  // namespace

std::string blinkDescription(const HeadModel& model) {
    if (model.blinkMorphs.empty()) return "blink: none (no morph target named *blink*): the eyes stay open";
    std::string names;
    for (const std::string& n : model.blinkMorphs) names += (names.empty() ? "'" : ", '") + n + "'";
    return "blink: morph target" + std::string(model.blinkMorphs.size() > 1 ? "s " : " ") + names;
}

std::string jawDescription(const HeadModel& model) {
    if (!model.jawMorph.empty()) return "jaw: morph target '" + model.jawMorph + "'";
    if (model.jawNode >= 0) return "jaw: joint '" + model.nodes[std::size_t(model.jawNode)].name + "'";
    std::string names;
    for (std::size_t i = 0; i < std::size(kJawMorphNames); ++i)
        names += std::string(i == 0 ? "" : i + 1 == std::size(kJawMorphNames) ? " or " : ", ") + kJawMorphNames[i];
    return "jaw: none (no morph target " + names + ", no joint Jaw; --jaw-morph or --jaw-joint NAME picks one): the mouth stays closed";
}

HeadModel loadHeadModel(const std::string& path, const LoadOptions& options) {
    const std::string bytes = readTextFile(path, std::size_t(1) << 30, "glTF");
    if (bytes.empty()) failInput(path, "", "empty file");
    bool binary = false;
    const std::string json = jsonOf(path, bytes, binary);
    for (const std::string& ext : requiredExtensions(json)) {
        if (std::find(kSupportedRequired.begin(), kSupportedRequired.end(), ext) == kSupportedRequired.end())
            failInput(path, "", "requires the glTF extension " + ext + ", which this renderer does not support");
    }

    tinygltf::TinyGLTF loader;
    tinygltf::Model gltf;
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromMemory(&gltf, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                        unsigned(bytes.size()), fs::path(path).parent_path().string())
                           : loader.LoadASCIIFromString(&gltf, &err, &warn, bytes.data(), unsigned(bytes.size()),
                                                        fs::path(path).parent_path().string());
    if (!ok) failInput(path, "", "not a valid glTF file: " + oneLine(err.empty() ? warn : err));

    HeadModel model;
    model.path = path;
    const Reader r{gltf, path};

    for (const auto& img : gltf.images) {
        Image out;
        if (img.image.empty() || img.width <= 0 || img.height <= 0)
            failInput(path, "image '" + (img.uri.empty() ? img.name : img.uri) + "'", "could not be loaded");
        const int comps = img.component, bytesPer = img.bits == 16 ? 2 : 1;
        if (comps < 1 || comps > 4 || std::size_t(img.width) * img.height * comps * bytesPer > img.image.size())
            failInput(path, "image '" + img.uri + "'", "unexpected pixel layout");
        out.width = img.width;
        out.height = img.height;
        out.rgba.resize(std::size_t(img.width) * img.height * 4);
        for (std::size_t i = 0; i < std::size_t(img.width) * img.height; ++i) {
            uint8_t px[4] = {0, 0, 0, 255};
            for (int c = 0; c < comps; ++c) px[c] = img.image[(i * comps + c) * bytesPer + (bytesPer - 1)];  // 16-bit: high byte (LE)
            if (comps <= 2) { px[3] = comps == 2 ? px[1] : 255; px[1] = px[2] = px[0]; }
            std::memcpy(&out.rgba[i * 4], px, 4);
        }
        model.images.push_back(std::move(out));
    }
    for (const auto& m : gltf.materials) {
        Material mat;
        const auto& pbr = m.pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() == 4) mat.baseColor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
        mat.metallic = float(pbr.metallicFactor);
        mat.roughness = float(pbr.roughnessFactor);
        mat.doubleSided = m.doubleSided;
        mat.name = m.name;
        if (pbr.baseColorTexture.index >= 0) {
            if (pbr.baseColorTexture.index >= int(gltf.textures.size())) failInput(path, "material '" + m.name + "'", "texture " + std::to_string(pbr.baseColorTexture.index) + " does not exist");
            const int source = gltf.textures[pbr.baseColorTexture.index].source;
            if (source < 0 || source >= int(model.images.size())) failInput(path, "material '" + m.name + "'", "texture has no image");
            mat.baseColorImage = source;
        }
        model.materials.push_back(mat);
    }

    model.nodes.resize(gltf.nodes.size());
    std::vector<int> parents(gltf.nodes.size(), -1);
    for (std::size_t i = 0; i < gltf.nodes.size(); ++i) {
        const auto& src = gltf.nodes[i];
        Node& n = model.nodes[i];
        n.name = src.name;
        n.local = localMatrix(src);
        n.mesh = src.mesh;
        n.skin = src.skin;
        if (n.mesh >= int(gltf.meshes.size())) failInput(path, "node " + std::to_string(i), "mesh " + std::to_string(n.mesh) + " does not exist");
        if (n.skin >= int(gltf.skins.size())) failInput(path, "node " + std::to_string(i), "skin " + std::to_string(n.skin) + " does not exist");
        for (int c : src.children) {
            if (c < 0 || c >= int(gltf.nodes.size()) || parents[c] >= 0 || c == int(i))
                failInput(path, "node " + std::to_string(i), "child " + std::to_string(c) + " is invalid or has two parents");
            parents[c] = int(i);
            n.children.push_back(c);
        }
    }
    for (std::size_t i = 0; i < parents.size(); ++i) model.nodes[i].parent = parents[i];
    // Cycles: every node must reach a root by walking up.
    for (std::size_t i = 0; i < parents.size(); ++i) {
        int at = int(i);
        for (std::size_t steps = 0; at >= 0; ++steps) {
            if (steps > parents.size()) failInput(path, "node " + std::to_string(i), "the node hierarchy has a cycle");
            at = parents[at];
        }
    }
    const int scene = gltf.defaultScene >= 0 && gltf.defaultScene < int(gltf.scenes.size()) ? gltf.defaultScene : (gltf.scenes.empty() ? -1 : 0);
    if (scene >= 0) {
        for (int root : gltf.scenes[scene].nodes)
            if (root >= 0 && root < int(model.nodes.size()) && parents[root] < 0) model.roots.push_back(root);
    } else {
        for (std::size_t i = 0; i < parents.size(); ++i)
            if (parents[i] < 0) model.roots.push_back(int(i));
    }

    for (std::size_t s = 0; s < gltf.skins.size(); ++s) {
        Skin skin;
        for (int j : gltf.skins[s].joints) {
            if (j < 0 || j >= int(model.nodes.size())) failInput(path, "skin " + std::to_string(s), "joint node " + std::to_string(j) + " does not exist");
            skin.joints.push_back(j);
        }
        if (gltf.skins[s].inverseBindMatrices >= 0) {
            const auto f = r.floats(gltf.skins[s].inverseBindMatrices, 16, "skin " + std::to_string(s) + " inverseBindMatrices");
            if (f.size() / 16 < skin.joints.size()) failInput(path, "skin " + std::to_string(s), "fewer inverse bind matrices than joints");
            for (std::size_t j = 0; j < skin.joints.size(); ++j) {
                glm::mat4 m;
                std::memcpy(glm::value_ptr(m), &f[j * 16], 16 * sizeof(float));
                skin.inverseBind.push_back(m);
            }
        } else {
            skin.inverseBind.assign(skin.joints.size(), glm::mat4(1.0f));
        }
        model.skins.push_back(std::move(skin));
    }

    // Which skin each mesh is drawn with decides whether its primitives keep joints.
    std::vector<int> meshSkin(gltf.meshes.size(), -1);
    for (const auto& n : model.nodes)
        if (n.mesh >= 0 && n.skin >= 0) meshSkin[n.mesh] = n.skin;
    for (std::size_t m = 0; m < gltf.meshes.size(); ++m) {
        const auto& src = gltf.meshes[m];
        Mesh mesh;
        mesh.name = src.name;
        const std::size_t jointCount = meshSkin[m] >= 0 ? model.skins[meshSkin[m]].joints.size() : 0;
        for (std::size_t p = 0; p < src.primitives.size(); ++p) {
            bool skinned = false;
            const std::string where = "mesh '" + src.name + "' primitive " + std::to_string(p);
            Primitive prim = readPrimitive(r, src.primitives[p], where, jointCount, skinned);
            if (prim.material >= int(model.materials.size())) failInput(path, where, "material " + std::to_string(prim.material) + " does not exist");
            mesh.primitives.push_back(std::move(prim));
        }
        std::size_t targets = 0;
        for (const auto& p : mesh.primitives) targets = std::max(targets, p.targets.size());
        for (auto& p : mesh.primitives)
            if (p.targets.size() != targets) failInput(path, "mesh '" + src.name + "'", "primitives have different numbers of morph targets");
        mesh.defaultWeights.assign(targets, 0.0f);
        for (std::size_t t = 0; t < std::min(targets, src.weights.size()); ++t) mesh.defaultWeights[t] = float(src.weights[t]);
        if (src.extras.Has("targetNames") && src.extras.Get("targetNames").IsArray()) {
            const auto& names = src.extras.Get("targetNames");
            for (std::size_t t = 0; t < names.ArrayLen(); ++t)
                mesh.targetNames.push_back(names.Get(int(t)).IsString() ? names.Get(int(t)).Get<std::string>() : std::string());
        }
        model.meshes.push_back(std::move(mesh));
    }
    chooseJawMorph(model, options.jawMorph);
    chooseBlinkMorphs(model);
    // A skinned node's primitives without joints would draw unskinned; give them joint 0 so
    // mixing is harmless (the spec requires skinned meshes to carry JOINTS_0 anyway).

    // The head node: a user-given name, else Head, else Neck.
    auto findNode = [&](const std::string& want) {
        for (std::size_t i = 0; i < model.nodes.size(); ++i)
            if (isHeadName(model.nodes[i].name, want)) return int(i);
        return -1;
    };
    if (!options.headNodeName.empty()) {
        model.headNode = findNode(lower(options.headNodeName));
        if (model.headNode < 0) failInput(path, "", "no node named '" + options.headNodeName + "' for the head");
    } else {
        model.headNode = findNode("head");
        if (model.headNode < 0) model.headNode = findNode("neck");
    }
    // The jaw bone: the one named, else a node named Jaw when no morph target opens the mouth.
    // A named bone wins over a morph target, so the mouth never opens twice.
    if (!options.jawJoint.empty()) {
        model.jawNode = findNode(lower(options.jawJoint));
        if (model.jawNode < 0) {
            std::string names;
            for (const Node& n : model.nodes) names += (names.empty() ? "" : ", ") + n.name;
            failInput(path, "", "no node named '" + options.jawJoint + "' for the jaw (--jaw-joint); the nodes are: " + names);
        }
        model.jawMorph.clear();
        for (Mesh& mesh : model.meshes) mesh.jawOpenTarget = -1;
    } else if (model.jawMorph.empty()) {
        model.jawNode = findNode("jaw");
    }
    PoseMatrices rest = computePose(model, glm::vec3(0.0f));
    if (model.jawNode >= 0) model.jawAxis = glm::normalize(glm::inverse(glm::mat3(rest.nodeGlobal[std::size_t(model.jawNode)])) * glm::vec3(1, 0, 0));
    if (model.headNode >= 0) {
        // Does rotating this node move anything? Only if a mesh node or a skin joint lies under it.
        std::vector<char> under(model.nodes.size(), 0);
        std::function<void(int)> mark = [&](int n) { under[n] = 1; for (int c : model.nodes[n].children) mark(c); };
        mark(model.headNode);
        bool moves = false;
        for (std::size_t i = 0; i < model.nodes.size(); ++i) {
            const Node& n = model.nodes[i];
            if (n.mesh < 0) continue;
            if (n.skin >= 0) {
                for (int j : model.skins[n.skin].joints) moves = moves || under[j];
            } else {
                moves = moves || under[i];
            }
        }
        model.pivot = glm::vec3(rest.nodeGlobal[model.headNode][3]);
        if (!moves) model.headNode = -1;  // e.g. a static mesh beside an empty "Head" marker
    }
    if (options.hasPivot) model.pivot = options.pivot;

    bool any = false;
    Bounds b{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        const Node& n = model.nodes[i];
        if (n.mesh < 0) continue;
        for (std::size_t p = 0; p < model.meshes[n.mesh].primitives.size(); ++p) {
            const Primitive& prim = model.meshes[n.mesh].primitives[p];
            for (uint32_t v = 0; v < prim.positions.size(); ++v) {
                const glm::vec3 q = posedVertex(model, rest, HeadPose{}, int(i), int(p), v);
                b.min = glm::min(b.min, q);
                b.max = glm::max(b.max, q);
                any = true;
            }
        }
    }
    if (!any || model.triangleCount() == 0) failInput(path, "", "the scene has no triangles to draw");
    model.bounds = b;
    model.headBounds = computeHeadBounds(model);
    if (model.headNode < 0 && model.nodes.size() > 0 && !options.hasPivot) {
        // A bare head mesh: turn about a point low in the middle of the head (the top of a
        // bust, computeHeadBounds), where a neck would be.
        const Bounds& h = model.headBounds;
        model.pivot = glm::vec3(h.centre().x, h.min.y + 0.2f * h.size().y, h.centre().z - 0.1f * h.size().z);
    }
    return model;
}

bool isMouthInterior(const HeadModel& model, int material) {
    if (material < 0 || material >= int(model.materials.size())) return false;
    const std::string n = lower(model.materials[material].name);
    return n.find("teeth") != std::string::npos || n.find("tooth") != std::string::npos || n.find("gum") != std::string::npos ||
           n.find("tongue") != std::string::npos;
}

bool isEyeWhite(const HeadModel& model, int material) {
    if (material < 0 || material >= int(model.materials.size())) return false;
    const std::string n = lower(model.materials[material].name);
    if (n.find("sclera") != std::string::npos) return true;
    if (n.find("eye") == std::string::npos) return false;
    for (const char* part : {"lash", "brow", "lid", "iris", "pupil", "cornea", "socket"})
        if (n.find(part) != std::string::npos) return false;
    return true;
}

bool isIris(const HeadModel& model, int material) {
    return material >= 0 && material < int(model.materials.size()) && lower(model.materials[material].name).find("iris") != std::string::npos;
}

EyeShape eyeShape(const Primitive& primitive) {
    EyeShape eye;
    if (primitive.positions.empty()) return eye;
    Bounds b{primitive.positions[0], primitive.positions[0]};
    for (const glm::vec3& p : primitive.positions) {
        b.min = glm::min(b.min, p);
        b.max = glm::max(b.max, p);
    }
    const glm::vec3 size = b.size();
    eye.centre[0] = eye.centre[1] = b.centre();
    eye.radius = 0.5f * size.y;
    if (size.x > 1.6f * size.y) {  // both eyes: each is a ball as wide as the box is tall
        eye.centre[0].x = b.min.x + eye.radius;
        eye.centre[1].x = b.max.x - eye.radius;
    }
    return eye;
}

HeadModel simplifyHead(const HeadModel& model, float headRatio, float mouthInteriorRatio) {
    HeadModel out = model;
    if (headRatio >= 1.0f && !(mouthInteriorRatio > 0.0f && mouthInteriorRatio < 1.0f)) return out;
    for (auto& mesh : out.meshes) {
        for (auto& p : mesh.primitives) {
            float ratio = headRatio;
            if (mouthInteriorRatio > 0.0f && isMouthInterior(model, p.material)) ratio = mouthInteriorRatio;
            if (ratio >= 1.0f) continue;
            ratio = std::max(ratio, 0.01f);
            const std::size_t target = std::size_t(double(p.indices.size()) * ratio) / 3 * 3;
            std::vector<uint32_t> simplified(p.indices.size());
            float error = 0.0f;
            // Borders stay put so the seams between primitives (face / back of head) do not open.
            simplified.resize(meshopt_simplify(simplified.data(), p.indices.data(), p.indices.size(), &p.positions[0].x,
                                               p.positions.size(), sizeof(glm::vec3), std::max<std::size_t>(target, 3), 0.05f,
                                               meshopt_SimplifyLockBorder, &error));
            if (simplified.empty()) continue;
            std::vector<uint32_t> remap(p.positions.size());
            const std::size_t unique = meshopt_optimizeVertexFetchRemap(remap.data(), simplified.data(), simplified.size(), p.positions.size());
            auto compact = [&](auto& attr) {
                if (attr.empty()) return;
                std::remove_reference_t<decltype(attr)> c(unique);
                for (std::size_t v = 0; v < remap.size(); ++v)
                    if (remap[v] != ~0u) c[remap[v]] = attr[v];
                attr = std::move(c);
            };
            compact(p.positions);
            compact(p.normals);
            compact(p.uvs);
            compact(p.joints);
            compact(p.weights);
            for (auto& t : p.targets) {
                compact(t.positionDelta);
                compact(t.normalDelta);
            }
            for (auto& i : simplified) i = remap[i];
            p.indices = std::move(simplified);
        }
    }
    return out;
}

float lodRatioForHeight(float pixelHeight, float fullDetailPixels, float minRatio) {
    if (!(pixelHeight > 0.0f) || !(fullDetailPixels > 0.0f)) return 1.0f;
    const float r = (pixelHeight / fullDetailPixels) * (pixelHeight / fullDetailPixels);
    return std::clamp(r, std::clamp(minRatio, 0.01f, 1.0f), 1.0f);
}

Bounds computeHeadBounds(const HeadModel& model) {
    // The head's nodes: the head node, everything under it, and its parent if that is a neck.
    std::vector<char> head(model.nodes.size(), 0);
    if (model.headNode >= 0) {
        std::vector<int> stack{model.headNode};
        while (!stack.empty()) {
            const int n = stack.back();
            stack.pop_back();
            head[n] = 1;
            stack.insert(stack.end(), model.nodes[n].children.begin(), model.nodes[n].children.end());
        }
        const int parent = model.nodes[model.headNode].parent;
        if (parent >= 0 && lower(model.nodes[parent].name).find("neck") != std::string::npos) head[parent] = 1;
    }
    const PoseMatrices rest = computePose(model, glm::vec3(0.0f));
    auto grow = [](Bounds& b, const glm::vec3& q) { b.min = glm::min(b.min, q), b.max = glm::max(b.max, q); };
    const Bounds none{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
    Bounds all = none, picked = none;
    bool any = false;
    std::vector<glm::vec3> points;
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        const Node& n = model.nodes[i];
        if (n.mesh < 0) continue;
        for (std::size_t p = 0; p < model.meshes[n.mesh].primitives.size(); ++p) {
            const Primitive& prim = model.meshes[n.mesh].primitives[p];
            const bool skinned = n.skin >= 0 && !prim.joints.empty();
            for (uint32_t v = 0; v < prim.positions.size(); ++v) {
                const glm::vec3 q = posedVertex(model, rest, HeadPose{}, int(i), int(p), v);
                points.push_back(q);
                grow(all, q);
                float onHead = head[i] ? 1.0f : 0.0f;
                if (skinned) {
                    onHead = 0.0f;
                    for (int c = 0; c < 4; ++c)
                        if (head[model.skins[n.skin].joints[prim.joints[v][c]]]) onHead += prim.weights[v][c];
                }
                if (onHead >= 0.5f) grow(picked, q), any = true;
            }
        }
    }
    if (points.empty()) return Bounds{};
    if (any) return picked;
    // No head found: take the top. A head is about as tall as it is deep and a body below it
    // is taller than deep, so a band of 1.25 depths from the top holds the head and some neck
    // of a bust or a statue in any unit and at any scale.
    const float band = 1.25f * all.size().z;
    if (band >= all.size().y || band < 0.1f * all.size().y) return all;
    Bounds top = none;
    for (const glm::vec3& q : points)
        if (q.y >= all.max.y - band) grow(top, q);
    return top;
}

Camera frameHead(const Bounds& bounds, float aspect, float orbitYaw, float orbitPitch, float zoom, glm::vec2 pan) {
    const float fovY = glm::radians(28.0f);
    const float tanY = std::tan(fovY * 0.5f), tanX = tanY * std::max(aspect, 1e-3f);
    const glm::vec3 size = glm::max(bounds.size(), glm::vec3(1e-6f));
    const float margin = 1.22f;  // room for the head to turn and nod
    const float distance = (std::max(0.5f * size.y / tanY, 0.5f * size.x / tanX) * margin + 0.5f * size.z) / std::max(zoom, 1e-3f);
    const glm::vec3 dir(std::sin(orbitYaw) * std::cos(orbitPitch), std::sin(orbitPitch), std::cos(orbitYaw) * std::cos(orbitPitch));
    // Panning moves the camera across its own image plane, by image heights at the centre's
    // distance, so the bounds' centre lands `pan` image heights from the middle.
    glm::vec3 centre = bounds.centre();
    if (pan != glm::vec2(0.0f)) {
        const glm::vec3 right = glm::normalize(glm::cross(-dir, glm::vec3(0, 1, 0))), up = glm::cross(right, -dir);
        centre -= (right * pan.x + up * pan.y) * (2.0f * distance * tanY);
    }
    Camera c;
    c.eye = centre + dir * distance;
    c.view = glm::lookAt(c.eye, centre, glm::vec3(0, 1, 0));
    const float radius = 0.5f * glm::length(size);
    c.projection = glm::perspective(fovY, aspect, std::max(distance - 2.0f * radius, distance * 0.02f), distance + 2.0f * radius);
    return c;
}

glm::vec2 projectToPixels(const Camera& camera, const glm::vec3& point, int width, int height) {
    const glm::vec4 clip = camera.projection * camera.view * glm::vec4(point, 1.0f);
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    return {(ndc.x * 0.5f + 0.5f) * float(width), (0.5f - ndc.y * 0.5f) * float(height)};
}

}  // namespace headmotion::render
