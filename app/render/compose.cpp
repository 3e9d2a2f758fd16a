#include "compose.h"

#include "headmotion/streaming.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <stb_easy_font.h>

namespace headmotion::render {

std::vector<Viewport> gridLayout(int n, int width, int height, int gap) {
    std::vector<Viewport> cells;
    if (n <= 0) return cells;
    int bestCols = 1;
    float bestScale = -1.0f;
    for (int cols = 1; cols <= n; ++cols) {
        const int rows = (n + cols - 1) / cols;
        const float cw = float(width) / cols, ch = float(height) / rows;
        const float scale = std::min(cw, ch);  // a head with its neck framed about square
        if (scale > bestScale + 1e-3f) { bestScale = scale; bestCols = cols; }
    }
    const int rows = (n + bestCols - 1) / bestCols;
    for (int i = 0; i < n; ++i) {
        const int r = i / bestCols, c = i % bestCols;
        const int x0 = c * width / bestCols, x1 = (c + 1) * width / bestCols;
        const int y0 = r * height / rows, y1 = (r + 1) * height / rows;
        const int g = n > 1 ? gap : 0;
        cells.push_back({x0 + g / 2, y0 + g / 2, x1 - x0 - g, y1 - y0 - g});
    }
    return cells;
}

namespace {
std::array<glm::vec3, 8> corners(const Bounds& b) {
    std::array<glm::vec3, 8> c;
    for (int i = 0; i < 8; ++i) c[i] = {i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z};
    return c;
}
}  // namespace

Viewport headScreenRect(const HeadModel& model, const Camera& camera, const glm::vec3& rotvec, const Viewport& viewport, int margin) {
    Bounds grown = model.bounds;
    const glm::vec3 pad = 0.04f * model.bounds.size();
    grown.min -= pad;
    grown.max += pad;
    const glm::mat3 turn(rotationFromRotvec(rotvec));
    const glm::mat4 viewProjection = camera.projection * camera.view;
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
    for (const glm::vec3& c : corners(grown))
        for (const glm::vec3& p : {c, model.pivot + turn * (c - model.pivot)}) {
            const glm::vec4 clip = viewProjection * glm::vec4(p, 1.0f);
            if (!(clip.w > 1e-6f)) return viewport;
            const float px = (clip.x / clip.w * 0.5f + 0.5f) * float(viewport.width);
            const float py = (0.5f - clip.y / clip.w * 0.5f) * float(viewport.height);
            x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
        }
    if (!std::isfinite(x0 + x1 + y0 + y1)) return viewport;
    const int left = std::clamp(int(std::floor(x0)) - margin, 0, viewport.width);
    const int right = std::clamp(int(std::ceil(x1)) + margin, 0, viewport.width);
    const int top = std::clamp(int(std::floor(y0)) - margin, 0, viewport.height);
    const int bottom = std::clamp(int(std::ceil(y1)) + margin, 0, viewport.height);
    return {viewport.x + left, viewport.y + top, right - left, bottom - top};
}

float headPixelHeight(const HeadModel& model, const Camera& camera, int height) {
    float y0 = 1e30f, y1 = -1e30f;
    for (const glm::vec3& c : corners(model.headBounds)) {
        const float y = projectToPixels(camera, c, height, height).y;
        y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    return std::isfinite(y1 - y0) ? y1 - y0 : float(height);
}

double jawLoudDb(const std::vector<double>& db) {
    if (db.empty()) return kJawFloorDb;
    std::vector<double> sorted = db;
    const std::size_t at = std::min(sorted.size() - 1, std::size_t(kJawLoudFraction * double(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + long(at), sorted.end());
    return std::max(sorted[at], kJawFloorDb);
}

float jawFromEnergy(double db, double loudDb, float maxOpen) {
    const double t = std::clamp((db - (loudDb - kJawRangeDb)) / kJawRangeDb, 0.0, 1.0);
    return float(t) * maxOpen;
}

std::vector<float> jawFromAudio(const Signal& audio, double fps, long frames, float maxOpen) {
    std::vector<float> jaw(std::max(0L, frames), 0.0f);
    if (audio.rate <= 0 || audio.frames() == 0 || frames <= 0) return jaw;
    const std::vector<double> db = frameEnergyDb(audio.channels == 1 ? audio : mixToMono(audio), fps, frames);
    const double loud = jawLoudDb(db);
    for (long k = 0; k < frames; ++k) jaw[k] = jawFromEnergy(db[k], loud, maxOpen);
    return jaw;
}

void drawSeparators(std::vector<uint8_t>& rgba, int width, int height, const std::vector<Viewport>& cells) {
    if (cells.size() < 2) return;
    std::vector<char> inside(std::size_t(width) * height, 0);
    for (const Viewport& v : cells)
        for (int y = std::max(0, v.y); y < std::min(height, v.y + v.height); ++y)
            std::fill(inside.begin() + std::size_t(y) * width + std::max(0, v.x), inside.begin() + std::size_t(y) * width + std::min(width, v.x + v.width), 1);
    for (std::size_t i = 0; i < inside.size(); ++i)
        if (!inside[i]) {
            uint8_t* p = &rgba[i * 4];
            p[0] = p[1] = p[2] = 90;
            p[3] = 255;
        }
}

void drawLabel(std::vector<uint8_t>& rgba, int width, int height, int x, int y, const std::string& text, int scale) {
    std::vector<char> str(text.begin(), text.end());
    str.push_back('\0');
    std::vector<float> quads(text.size() * 270 + 64);  // stb_easy_font's worst case is ~270 floats a char
    const int count = stb_easy_font_print(0.0f, 0.0f, str.data(), nullptr, quads.data(), int(quads.size() * sizeof(float)));
    auto fill = [&](int ox, int oy, uint8_t value) {
        for (int q = 0; q < count; ++q) {
            const float* v = &quads[q * 16];  // 4 vertices of (x, y, z, colour)
            const int qx0 = x + ox + int(std::lround(v[0] * scale)), qy0 = y + oy + int(std::lround(v[1] * scale));
            const int qx1 = x + ox + int(std::lround(v[8] * scale)), qy1 = y + oy + int(std::lround(v[9] * scale));
            for (int py = std::max(0, qy0); py < std::min(height, qy1); ++py)
                for (int px = std::max(0, qx0); px < std::min(width, qx1); ++px) {
                    uint8_t* p = &rgba[(std::size_t(py) * width + px) * 4];
                    p[0] = p[1] = p[2] = value;
                    p[3] = 255;
                }
        }
    };
    fill(scale, scale, 20);
    fill(0, 0, 245);
}

}  // namespace headmotion::render
