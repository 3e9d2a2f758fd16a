// make_fallback_head OUT.glb — writes the project's own head: a modelled head and neck (cm,
// +Y up, facing +Z like the ICT head) skinned to two joints, NeckBase -> Head (the neck pivot),
// with a jawOpen morph target that opens a mouth slit onto a dark mouth cavity, and eyes whose
// upper lids close by the morph targets eyeBlink_L and eyeBlink_R (ARKit's names).
// Deterministic; its output is committed as assets/fallback_head.glb (regenerate with the
// `fallback_head_asset` build target), so the app runs without ../shared.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double len(V3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

double gauss(double a, double b) { return std::exp(-(a * a + b * b)); }
double smoothstep(double e0, double e1, double x) {
    const double t = std::fmin(std::fmax((x - e0) / (e1 - e0), 0.0), 1.0);
    return t * t * (3 - 2 * t);
}

constexpr double kPi = 3.14159265358979323846;
const V3 kHeadCentre{0, 2, 0};
const V3 kNeckBase{0, -16, -1}, kHeadJoint{0, -7, -1};
const V3 kJawHinge{0, -2.0, -1.5};
constexpr double kJawAngle = 0.38;  // radians at jawOpen = 1
constexpr double kMouthY = -4.6;

struct Part {
    std::vector<V3> p, n, morphP, morphN;
    std::vector<V3> blinkP, blinkN;  // the lid's closing, for a lid part (else empty: no motion)
    int blinkSide = -1;              // 0: the head's left eye (+X), 1: its right; -1: not a lid
    std::vector<double> jaw;  // jaw weight per vertex
    std::vector<uint32_t> idx;
    int material = 0;
    uint32_t add(V3 pos, double jawWeight) {
        p.push_back(pos);
        jaw.push_back(jawWeight);
        return uint32_t(p.size() - 1);
    }
    void tri(uint32_t a, uint32_t b, uint32_t c) { idx.insert(idx.end(), {a, b, c}); }
};

V3 rotateX(V3 v, double a) { return {v.x, v.y * std::cos(a) - v.z * std::sin(a), v.y * std::sin(a) + v.z * std::cos(a)}; }

// Normals from faces, then the jaw morph: the jaw region turns down about the hinge.
void finish(Part& part) {
    part.n.assign(part.p.size(), V3{});
    for (std::size_t t = 0; t < part.idx.size(); t += 3) {
        const V3 f = cross(part.p[part.idx[t + 1]] - part.p[part.idx[t]], part.p[part.idx[t + 2]] - part.p[part.idx[t]]);
        for (int k = 0; k < 3; ++k) part.n[part.idx[t + k]] = part.n[part.idx[t + k]] + f;
    }
    for (auto& v : part.n) v = len(v) > 0 ? v * (1.0 / len(v)) : V3{0, 0, 1};
    for (std::size_t i = 0; i < part.p.size(); ++i) {
        const double a = kJawAngle * part.jaw[i];  // positive about +X turns +Z towards -Y: the chin goes down
        const V3 moved = rotateX(part.p[i] - kJawHinge, a) + kJawHinge;
        part.morphP.push_back(moved - part.p[i]);
        part.morphN.push_back(rotateX(part.n[i], a) - part.n[i]);
    }
}

// The head surface point for direction angles (u around from the front, v down from the top).
V3 headPoint(double u, double v) {
    const V3 d{std::sin(v) * std::sin(u), std::cos(v), std::sin(v) * std::cos(u)};
    V3 p{7.4 * d.x, 10.6 * d.y, (d.z > 0 ? 9.4 : 10.0) * d.z};
    p = p + kHeadCentre;
    const double below = std::fmax(0.0, -(p.y - 1.0) / 10.0);   // 0 above the cheeks, 1 at the chin
    p.x *= 1.0 - 0.28 * below * below;                           // narrower jaw
    const double front = smoothstep(0.2, 0.8, d.z);
    p.z += front * (2.4 * gauss(p.x / (0.9 + 0.25 * std::fmax(0.0, 1.5 - p.y)), (p.y + 0.6) / 1.9) * smoothstep(-3.2, 1.5, p.y)  // nose
                    - 1.0 * gauss((std::fabs(p.x) - 3.0) / 1.5, (p.y - 2.3) / 1.1)                                    // eye sockets
                    + 0.5 * gauss(p.x / 4.0, (p.y - 3.9) / 0.8)                                                        // brow
                    + 0.55 * gauss(p.x / 2.1, (p.y - kMouthY) / 0.8)                                                    // lips
                    + 0.9 * gauss(p.x / 2.2, (p.y + 8.0) / 1.3)                                                          // chin
                    + 0.4 * gauss((std::fabs(p.x) - 4.2) / 1.4, (p.y - 0.3) / 1.2));                                   // cheekbones
    const double side = smoothstep(0.75, 0.95, std::fabs(d.x));
    p.x += (p.x > 0 ? 1 : -1) * side * 1.3 * gauss((p.y - 1.0) / 2.2, (p.z + 0.8) / 1.3);  // ears
    return p;
}

constexpr double kMouthCorner = 2.4;  // cm from the middle to a mouth corner

// How much the jaw morph moves a point: nothing above the mouth line; directly under the slit
// fully, easing in below the corners so the cheeks stretch rather than tear; fading towards
// the back (z) and under the chin into the neck (y).
double jawWeightAt(V3 p, bool lowerLip = false) {
    if (p.y > kMouthY + 1e-6) return 0.0;
    const double slit = smoothstep(kMouthCorner, 0.45 * kMouthCorner, std::fabs(p.x));
    const double below = lowerLip ? 0.0 : smoothstep(kMouthY, kMouthY - 1.5, p.y);
    return smoothstep(-2.5, 3.0, p.z) * smoothstep(-11.5, -9.0, p.y) * std::fmax(slit, below);
}

Part makeHead() {
    Part h;
    const int rings = 56, segs = 64;
    // Ring latitudes, with one ring exactly at the mouth line (found by bisection on y).
    std::vector<double> vs(rings + 1);
    for (int i = 0; i <= rings; ++i) vs[i] = kPi * i / rings;
    double lo = 0.5 * kPi, hi = kPi;
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (headPoint(0.0, mid).y > kMouthY ? lo : hi) = mid;
    }
    int mouthRing = 1;
    for (int i = 1; i < rings; ++i)
        if (std::fabs(vs[i] - lo) < std::fabs(vs[mouthRing] - lo)) mouthRing = i;
    vs[mouthRing] = lo;
    std::vector<std::vector<uint32_t>> upper(rings + 1, std::vector<uint32_t>(segs)), lower = upper;
    const uint32_t top = h.add(headPoint(0, 0), 0.0);
    for (int i = 1; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const double u = 2 * kPi * j / segs - (j > segs / 2 ? 2 * kPi : 0);
            const V3 p = headPoint(u, vs[i]);
            upper[i][j] = lower[i][j] = h.add(p, i == mouthRing ? 0.0 : jawWeightAt(p));
            if (i == mouthRing && p.z > 0.0 && std::fabs(p.x) < kMouthCorner - 1e-9) {
                // The slit: the upper lip keeps these vertices, the lower lip gets copies the jaw moves.
                lower[i][j] = h.add(p, jawWeightAt(p, true));
            }
        }
    const uint32_t bottom = h.add(headPoint(0, kPi), 0.0);
    for (int j = 0; j < segs; ++j) {
        const int k = (j + 1) % segs;
        h.tri(top, upper[1][j], upper[1][k]);
        h.tri(bottom, lower[rings - 1][k], lower[rings - 1][j]);
    }
    for (int i = 1; i + 1 < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const int k = (j + 1) % segs;
            const uint32_t a = lower[i][j], b = lower[i][k], c = upper[i + 1][j], d = upper[i + 1][k];
            h.tri(a, c, d);
            h.tri(a, d, b);
        }
    // The neck: an elliptic tube from the shoulders into the head, with a cap at the bottom.
    const int neckRings = 14;
    const uint32_t first = uint32_t(h.p.size());
    for (int i = 0; i <= neckRings; ++i) {
        const double y = -17.0 + 13.0 * i / neckRings;
        const double flare = 1.0 + 0.45 * smoothstep(-13.5, -17.0, y);  // towards the shoulders
        for (int j = 0; j < segs; ++j) {
            const double u = 2 * kPi * j / segs;
            h.add({5.4 * flare * std::sin(u), y, -1.2 + 5.6 * flare * std::cos(u)}, 0.0);
        }
    }
    for (int i = 0; i < neckRings; ++i)
        for (int j = 0; j < segs; ++j) {
            const int k = (j + 1) % segs;
            const uint32_t a = first + i * segs + j, b = first + i * segs + k, c = a + segs, d = b + segs;
            h.tri(a, d, c);
            h.tri(a, b, d);
        }
    const uint32_t cap = h.add({0, -17.0, -1.2}, 0.0);
    for (int j = 0; j < segs; ++j) h.tri(cap, first + (j + 1) % segs, first + j);
    h.material = 0;
    return h;
}

Part makeEllipsoid(V3 centre, V3 radii, int rings, int segs, int material, double jawWeight) {
    Part e;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segs; ++j) {
            const double v = kPi * i / rings, u = 2 * kPi * j / segs;
            e.add({centre.x + radii.x * std::sin(v) * std::sin(u), centre.y + radii.y * std::cos(v), centre.z + radii.z * std::sin(v) * std::cos(u)}, jawWeight);
        }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const uint32_t a = i * (segs + 1) + j, b = a + 1, c = a + segs + 1, d = c + 1;
            e.tri(a, c, d);
            e.tri(a, d, b);
        }
    e.material = material;
    return e;
}

struct Glb {
    std::string bin;
    std::ostringstream views, accessors;
    int viewCount = 0, accessorCount = 0;

    int addView(const void* data, std::size_t bytes, int target, int stride = 0) {
        while (bin.size() % 4) bin.push_back('\0');
        if (viewCount) views << ",";
        views << "{\"buffer\":0,\"byteOffset\":" << bin.size() << ",\"byteLength\":" << bytes;
        if (stride) views << ",\"byteStride\":" << stride;  // glTF: needed when accessors share the view
        if (target) views << ",\"target\":" << target;
        views << "}";
        bin.append(static_cast<const char*>(data), bytes);
        return viewCount++;
    }
    int addFloats(const std::vector<V3>& v, bool minMax, int target = 34962) {
        std::vector<float> f;
        double mn[3] = {1e30, 1e30, 1e30}, mx[3] = {-1e30, -1e30, -1e30};
        for (const V3& p : v) {
            const double c[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; ++k) {
                f.push_back(float(c[k]));
                mn[k] = std::fmin(mn[k], double(float(c[k])));
                mx[k] = std::fmax(mx[k], double(float(c[k])));
            }
        }
        const int view = addView(f.data(), f.size() * 4, target);
        if (accessorCount) accessors << ",";
        accessors << "{\"bufferView\":" << view << ",\"componentType\":5126,\"count\":" << v.size() << ",\"type\":\"VEC3\"";
        if (minMax) {
            char buf[256];
            std::snprintf(buf, sizeof buf, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", mn[0], mn[1], mn[2], mx[0], mx[1], mx[2]);
            accessors << buf;
        }
        accessors << "}";
        return accessorCount++;
    }
    // A VEC3 accessor of zeros that all such accessors share one buffer view for (sized for
    // the first, the largest part: the head), so absent morphs cost no space.
    int zeroView = -1;
    std::size_t zeroCount = 0;
    int addZeros(std::size_t count, bool minMax) {
        if (zeroView < 0 || count > zeroCount) {
            const std::vector<float> zeros(count * 3, 0.0f);
            zeroView = addView(zeros.data(), zeros.size() * 4, 34962, 12);
            zeroCount = count;
        }
        if (accessorCount) accessors << ",";
        accessors << "{\"bufferView\":" << zeroView << ",\"componentType\":5126,\"count\":" << count << ",\"type\":\"VEC3\"";
        if (minMax) accessors << ",\"min\":[0,0,0],\"max\":[0,0,0]";
        accessors << "}";
        return accessorCount++;
    }
    int addRaw(const void* data, std::size_t bytes, std::size_t count, int componentType, const char* type, int target, bool normalized = false) {
        const int view = addView(data, bytes, target);
        if (accessorCount) accessors << ",";
        accessors << "{\"bufferView\":" << view << ",\"componentType\":" << componentType << ",\"count\":" << count << ",\"type\":\"" << type << "\"";
        if (normalized) accessors << ",\"normalized\":true";
        accessors << "}";
        return accessorCount++;
    }
};

double headWeight(V3 p) { return smoothstep(-11.0, -5.5, p.y); }

}  // namespace

// An upper eyelid: a skin-coloured spherical cap over the eyeball, open from the top (polar
// angle 0 about +Y) down to kLidOpen; its blink morph stretches it down to kLidShut, past the
// iris. The lid's radius leaves room for the morph's straight-line path at half weight
// (a chord of the 71-degree sweep comes within cos(35.5 deg) = 0.81 of the radius).
constexpr double kLidOpen = 0.95, kLidShut = 2.19, kLidRadius = 1.25 * 1.26;

Part makeLid(V3 eye, int side) {
    Part lid;
    lid.blinkSide = side;
    constexpr int rings = 8, segs = 14;
    auto at = [&](double theta, double phi) {
        return V3{eye.x + kLidRadius * std::sin(theta) * std::sin(phi), eye.y + kLidRadius * std::cos(theta),
                  eye.z + kLidRadius * std::sin(theta) * std::cos(phi)};
    };
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segs; ++j) {
            const double f = double(i) / rings, phi = -1.45 + 2.9 * j / segs;
            const V3 open = at(f * kLidOpen, phi), shut = at(f * kLidShut, phi);
            lid.add(open, 0.0);
            lid.blinkP.push_back(shut - open);
            lid.blinkN.push_back((shut - eye) * (1.0 / kLidRadius) - (open - eye) * (1.0 / kLidRadius));
        }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            const uint32_t a = i * (segs + 1) + j, b = a + 1, c = a + segs + 1, d = c + 1;
            lid.tri(a, c, d);
            lid.tri(a, d, b);
        }
    lid.material = 0;
    return lid;
}

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: make_fallback_head OUT.glb\n";
        return 1;
    }
    std::vector<Part> parts;
    parts.push_back(makeHead());
    parts.push_back(makeEllipsoid({0, kMouthY - 0.4, 4.6}, {2.0, 1.1, 2.0}, 10, 16, 1, 0.0));  // mouth cavity
    for (double side : {-1.0, 1.0}) parts.push_back(makeEllipsoid({side * 3.0, 2.3, 6.9}, {1.25, 1.25, 1.25}, 12, 16, 2, 0.0));  // eyeballs
    for (double side : {-1.0, 1.0}) parts.push_back(makeEllipsoid({side * 3.0, 2.3, 7.82}, {0.55, 0.55, 0.42}, 8, 12, 3, 0.0));  // irises
    parts.push_back(makeLid({3.0, 2.3, 6.9}, 0));    // the head's left eye is at +X
    parts.push_back(makeLid({-3.0, 2.3, 6.9}, 1));
    // The cavity's floor follows the jaw a little so the opening is dark all the way down.
    for (std::size_t i = 0; i < parts[1].p.size(); ++i) parts[1].jaw[i] = parts[1].p[i].y < kMouthY - 0.4 ? 0.8 : 0.0;

    Glb glb;
    std::ostringstream prims;
    for (std::size_t k = 0; k < parts.size(); ++k) {
        Part& part = parts[k];
        finish(part);
        std::vector<uint8_t> joints;
        std::vector<float> weights;
        for (const V3& p : part.p) {
            const double w = headWeight(p);
            // A slot of zero weight names joint 0 (the glTF validator's ACCESSOR_JOINTS_USED_ZERO_WEIGHT).
            joints.insert(joints.end(), {0, uint8_t(w > 0.0 ? 1 : 0), 0, 0});
            weights.insert(weights.end(), {float(1.0 - w), float(w), 0.0f, 0.0f});
        }
        const int pos = glb.addFloats(part.p, true);
        const int nrm = glb.addFloats(part.n, false);
        const int jnt = glb.addRaw(joints.data(), joints.size(), part.p.size(), 5121, "VEC4", 34962);
        const int wgt = glb.addRaw(weights.data(), weights.size() * 4, part.p.size(), 5126, "VEC4", 34962);
        const int idx = glb.addRaw(part.idx.data(), part.idx.size() * 4, part.idx.size(), 5125, "SCALAR", 34963);
        const int mp = glb.addFloats(part.morphP, true);
        const int mn = glb.addFloats(part.morphN, false);
        // glTF: every primitive of a mesh has the same targets; a part's blink deltas are zero
        // unless it is that eye's lid.
        int blink[2][2];
        for (int side = 0; side < 2; ++side) {
            blink[side][0] = part.blinkSide == side ? glb.addFloats(part.blinkP, true) : glb.addZeros(part.p.size(), true);
            blink[side][1] = part.blinkSide == side ? glb.addFloats(part.blinkN, false) : glb.addZeros(part.p.size(), false);
        }
        if (k) prims << ",";
        prims << "{\"attributes\":{\"POSITION\":" << pos << ",\"NORMAL\":" << nrm << ",\"JOINTS_0\":" << jnt << ",\"WEIGHTS_0\":" << wgt
              << "},\"indices\":" << idx << ",\"material\":" << part.material << ",\"targets\":[{\"POSITION\":" << mp << ",\"NORMAL\":" << mn << "}";
        for (int side = 0; side < 2; ++side) prims << ",{\"POSITION\":" << blink[side][0] << ",\"NORMAL\":" << blink[side][1] << "}";
        prims << "]}";
    }
    // Inverse bind matrices: the joints are pure translations at rest.
    const float ibm[32] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-kNeckBase.x), float(-kNeckBase.y), float(-kNeckBase.z), 1,
                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-kHeadJoint.x), float(-kHeadJoint.y), float(-kHeadJoint.z), 1};
    const int ibmAccessor = glb.addRaw(ibm, sizeof ibm, 2, 5126, "MAT4", 0);
    while (glb.bin.size() % 4) glb.bin.push_back('\0');

    std::ostringstream json;
    json << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"headmotion make_fallback_head\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1]}],"
         << "\"nodes\":[{\"name\":\"FallbackHead\",\"mesh\":0,\"skin\":0},"
         << "{\"name\":\"NeckBase\",\"translation\":[" << kNeckBase.x << "," << kNeckBase.y << "," << kNeckBase.z << "],\"children\":[2]},"
         << "{\"name\":\"Head\",\"translation\":[" << kHeadJoint.x - kNeckBase.x << "," << kHeadJoint.y - kNeckBase.y << "," << kHeadJoint.z - kNeckBase.z << "]}],"
         << "\"skins\":[{\"name\":\"NeckHead\",\"joints\":[1,2],\"skeleton\":1,\"inverseBindMatrices\":" << ibmAccessor << "}],"
         << "\"meshes\":[{\"name\":\"FallbackHead\",\"weights\":[0,0,0],\"extras\":{\"targetNames\":[\"jawOpen\",\"eyeBlink_L\",\"eyeBlink_R\"]},\"primitives\":[" << prims.str() << "]}],"
         << "\"materials\":["
         << "{\"name\":\"Skin\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.72,0.52,0.42,1],\"metallicFactor\":0,\"roughnessFactor\":0.6}},"
         << "{\"name\":\"MouthInside\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.18,0.04,0.04,1],\"metallicFactor\":0,\"roughnessFactor\":0.8}},"
         << "{\"name\":\"Sclera\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.9,0.9,0.88,1],\"metallicFactor\":0,\"roughnessFactor\":0.3}},"
         << "{\"name\":\"Iris\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.12,0.08,0.05,1],\"metallicFactor\":0,\"roughnessFactor\":0.3}}],"
         << "\"accessors\":[" << glb.accessors.str() << "],\"bufferViews\":[" << glb.views.str() << "],"
         << "\"buffers\":[{\"byteLength\":" << glb.bin.size() << "}]}";
    std::string text = json.str();
    while (text.size() % 4) text.push_back(' ');

    auto u32 = [](std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
    std::string out = "glTF";
    u32(out, 2);
    u32(out, uint32_t(12 + 8 + text.size() + 8 + glb.bin.size()));
    u32(out, uint32_t(text.size()));
    u32(out, 0x4E4F534A);
    out += text;
    u32(out, uint32_t(glb.bin.size()));
    u32(out, 0x004E4942);
    out += glb.bin;

    const std::string temp = std::string(argv[1]) + ".tmp";
    {
        std::ofstream f(temp, std::ios::binary);
        f.write(out.data(), std::streamsize(out.size()));
        if (!f) {
            std::cerr << argv[1] << ": cannot write\n";
            return 2;
        }
    }
    if (std::rename(temp.c_str(), argv[1]) != 0) {
        std::cerr << argv[1] << ": cannot rename into place\n";
        return 2;
    }
    std::cout << argv[1] << ": " << out.size() << " bytes\n";
    return 0;
}
