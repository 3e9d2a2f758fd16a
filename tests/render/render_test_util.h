// Small helpers shared by the render tests: image statistics and hand-made glTF files.
#pragma once
#include <cmath>
#include "build_paths.h"
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.h"

namespace headmotion::test {

inline std::string fallbackHeadPath() { return std::string(HEADMOTION_SOURCE_DIR) + "/assets/fallback_head.glb"; }

// Whether glvnd finds an EGL vendor (Debian's libegl-mesa0): what a machine may lack, so the
// EGL path's tests skip without one and fail when one is there but EGL makes no context.
inline bool eglVendorInstalled() {
    for (const char* dir : {"/usr/share/glvnd/egl_vendor.d", "/etc/glvnd/egl_vendor.d"}) {
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(dir, ec))
            if (e.path().extension() == ".json") return true;
    }
    return false;
}

inline std::string ictHeadPath() {
    const std::string shared = sharedDir();
    if (shared.empty()) return {};
    const std::string p = shared + "/assets/ict-facekit/ict_head_skinned.glb";
    return fileExists(p) ? p : std::string();
}

// Fraction of pixels whose colour differs from the top-left pixel (the background) by more
// than `threshold` in some channel.
inline double foregroundFraction(const std::vector<uint8_t>& rgba, int x0, int y0, int w, int h, int stride, int threshold = 12) {
    const uint8_t* bg = &rgba[(std::size_t(y0) * stride + x0) * 4];
    long count = 0;
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) {
            const uint8_t* p = &rgba[(std::size_t(y) * stride + x) * 4];
            for (int c = 0; c < 3; ++c)
                if (std::abs(int(p[c]) - int(bg[c])) > threshold) {
                    ++count;
                    break;
                }
        }
    return double(count) / (double(w) * h);
}

struct ImageDifference {
    double meanAbs = 0;          // mean absolute channel difference, 0..255
    double fractionOver = 0;     // pixels with a channel differing by more than the threshold
};

inline ImageDifference compareImages(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int threshold = 24) {
    ImageDifference d;
    if (a.size() != b.size() || a.empty()) return {255.0, 1.0};
    long over = 0;
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); i += 4) {
        bool big = false;
        for (int c = 0; c < 3; ++c) {
            const int diff = std::abs(int(a[i + c]) - int(b[i + c]));
            sum += diff;
            big = big || diff > threshold;
        }
        over += big;
    }
    d.meanAbs = sum / (double(a.size()) / 4.0 * 3.0);
    d.fractionOver = double(over) / (double(a.size()) / 4.0);
    return d;
}

// A textured, normal-less, unskinned quad facing +Z as a .gltf with its buffer and image in
// separate files (quad.bin, red.png written beside it by the caller's `pngBytes`).
inline void writeQuadGltf(const std::string& dir, const std::string& bufferUri, bool withTexture, const std::string& extraTopLevel = "") {
    const float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::string bin(reinterpret_cast<const char*>(pos), sizeof pos);
    bin.append(reinterpret_cast<const char*>(uv), sizeof uv);
    bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
    bin.append(2, '\0');
    if (bufferUri == "quad.bin") writeFile(dir + "/quad.bin", bin);
    std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)" + extraTopLevel +
                       R"("nodes":[{"name":"Box","mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"material":0}]}],)"
                       R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0,"roughnessFactor":0.9)" +
                       std::string(withTexture ? R"(,"baseColorTexture":{"index":0})" : "") + R"(}}],)" +
                       std::string(withTexture ? R"("textures":[{"source":0}],"images":[{"uri":"red.png"}],)" : "") +
                       R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},)"
                       R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],)"
                       R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},{"buffer":0,"byteOffset":80,"byteLength":12}],)"
                       R"("buffers":[{"uri":")" + bufferUri + R"(","byteLength":)" + std::to_string(bin.size()) + "}]}";
    writeFile(dir + "/quad.gltf", json);
}

}  // namespace headmotion::test
