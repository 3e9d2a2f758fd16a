// Canvas, built-in bitmap font and PNG output for the report's figures.
#include "headmotion/systems.h"
#include "headmotion/plot.h"

#include "headmotion/error.h"
#include "headmotion/table.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <ostream>

#define STB_IMAGE_WRITE_STATIC  // private copy: no symbol clash with anyone else's stb
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace headmotion {
namespace {

constexpr int kGlyphW = 5, kGlyphRows = 9, kCellW = 6, kMaxSide = 16384;

struct Glyph {
    char c;
    std::array<const char*, kGlyphRows> rows;
};

// 5x7 bitmap glyphs for ASCII 32..126, 9 rows each: rows 0..6 above the baseline, rows 7..8
// for descenders. '#' is ink. Drawn by hand for this project.
constexpr Glyph kGlyphs[] = {
{' ', {".....", ".....", ".....", ".....", ".....", ".....", ".....", ".....", "....."}},
{'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#..", ".....", "....."}},
{'"', {".#.#.", ".#.#.", ".....", ".....", ".....", ".....", ".....", ".....", "....."}},
{'#', {".#.#.", ".#.#.", "#####", ".#.#.", "#####", ".#.#.", ".#.#.", ".....", "....."}},
{'$', {"..#..", ".####", "#.#..", ".###.", "..#.#", "####.", "..#..", ".....", "....."}},
{'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##", ".....", "....."}},
{'&', {".##..", "#..#.", "#.#..", ".#...", "#.#.#", "#..#.", ".##.#", ".....", "....."}},
{'\'', {"..#..", "..#..", ".....", ".....", ".....", ".....", ".....", ".....", "....."}},
{'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#.", ".....", "....."}},
{')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#...", ".....", "....."}},
{'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", ".....", ".....", "....."}},
{'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", ".....", ".....", "....."}},
{',', {".....", ".....", ".....", ".....", ".....", ".##..", ".##..", "..#..", ".#..."}},
{'-', {".....", ".....", ".....", "#####", ".....", ".....", ".....", ".....", "....."}},
{'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##..", ".....", "....."}},
{'/', {".....", "....#", "...#.", "..#..", ".#...", "#....", ".....", ".....", "....."}},
{'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.", ".....", "....."}},
{'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.", ".....", "....."}},
{'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####", ".....", "....."}},
{'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###.", ".....", "....."}},
{'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#.", ".....", "....."}},
{'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###.", ".....", "....."}},
{'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###.", ".....", "....."}},
{'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#...", ".....", "....."}},
{'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###.", ".....", "....."}},
{'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##..", ".....", "....."}},
{':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", ".....", ".....", "....."}},
{';', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "..#..", ".#...", "....."}},
{'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#.", ".....", "....."}},
{'=', {".....", ".....", "#####", ".....", "#####", ".....", ".....", ".....", "....."}},
{'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#...", ".....", "....."}},
{'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#..", ".....", "....."}},
{'@', {".###.", "#...#", "....#", ".##.#", "#.#.#", "#.#.#", ".###.", ".....", "....."}},
{'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#", ".....", "....."}},
{'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####.", ".....", "....."}},
{'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###.", ".....", "....."}},
{'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###..", ".....", "....."}},
{'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####", ".....", "....."}},
{'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#....", ".....", "....."}},
{'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####", ".....", "....."}},
{'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#", ".....", "....."}},
{'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.", ".....", "....."}},
{'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##..", ".....", "....."}},
{'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#", ".....", "....."}},
{'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####", ".....", "....."}},
{'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#", ".....", "....."}},
{'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#", ".....", "....."}},
{'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.", ".....", "....."}},
{'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#....", ".....", "....."}},
{'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#", ".....", "....."}},
{'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#", ".....", "....."}},
{'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####.", ".....", "....."}},
{'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#..", ".....", "....."}},
{'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.", ".....", "....."}},
{'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#..", ".....", "....."}},
{'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#.", ".....", "....."}},
{'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#", ".....", "....."}},
{'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#..", ".....", "....."}},
{'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####", ".....", "....."}},
{'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###.", ".....", "....."}},
{'\\', {".....", "#....", ".#...", "..#..", "...#.", "....#", ".....", ".....", "....."}},
{']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###.", ".....", "....."}},
{'^', {"..#..", ".#.#.", "#...#", ".....", ".....", ".....", ".....", ".....", "....."}},
{'_', {".....", ".....", ".....", ".....", ".....", ".....", ".....", "#####", "....."}},
{'`', {".#...", "..#..", ".....", ".....", ".....", ".....", ".....", ".....", "....."}},
{'a', {".....", ".....", ".###.", "....#", ".####", "#...#", ".####", ".....", "....."}},
{'b', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "####.", ".....", "....."}},
{'c', {".....", ".....", ".###.", "#....", "#....", "#...#", ".###.", ".....", "....."}},
{'d', {"....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####", ".....", "....."}},
{'e', {".....", ".....", ".###.", "#...#", "#####", "#....", ".###.", ".....", "....."}},
{'f', {"..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#...", ".....", "....."}},
{'g', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
{'h', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#", ".....", "....."}},
{'i', {"..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###.", ".....", "....."}},
{'j', {"...#.", ".....", "..##.", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
{'k', {"#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#.", ".....", "....."}},
{'l', {".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.", ".....", "....."}},
{'m', {".....", ".....", "##.#.", "#.#.#", "#.#.#", "#.#.#", "#.#.#", ".....", "....."}},
{'n', {".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#", ".....", "....."}},
{'o', {".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###.", ".....", "....."}},
{'p', {".....", ".....", "####.", "#...#", "#...#", "#...#", "####.", "#....", "#...."}},
{'q', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", "....#"}},
{'r', {".....", ".....", "#.##.", "##..#", "#....", "#....", "#....", ".....", "....."}},
{'s', {".....", ".....", ".####", "#....", ".###.", "....#", "####.", ".....", "....."}},
{'t', {".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##.", ".....", "....."}},
{'u', {".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#", ".....", "....."}},
{'v', {".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#..", ".....", "....."}},
{'w', {".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#.", ".....", "....."}},
{'x', {".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", ".....", "....."}},
{'y', {".....", ".....", "#...#", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
{'z', {".....", ".....", "#####", "...#.", "..#..", ".#...", "#####", ".....", "....."}},
{'{', {"...#.", "..#..", "..#..", ".#...", "..#..", "..#..", "...#.", ".....", "....."}},
{'|', {"..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "....."}},
{'}', {".#...", "..#..", "..#..", "...#.", "..#..", "..#..", ".#...", ".....", "....."}},
{'~', {".....", ".....", ".#...", "#.#.#", "...#.", ".....", ".....", ".....", "....."}},
};

const Glyph& glyphFor(char c) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 32 || u > 126) u = '?';
    return kGlyphs[u - 32];
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background) : width_(width), height_(height) {
    if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
        failInput("canvas", "", "size " + std::to_string(width) + "x" + std::to_string(height) +
                                    " is outside 1.." + std::to_string(kMaxSide));
    rgb_.resize(static_cast<size_t>(width) * height * 3);
    for (size_t i = 0; i < rgb_.size(); i += 3) {
        rgb_[i] = background.r;
        rgb_[i + 1] = background.g;
        rgb_[i + 2] = background.b;
    }
}

Rgb Canvas::pixel(int x, int y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return kWhite;
    const uint8_t* p = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
    return {p[0], p[1], p[2]};
}

void Canvas::setPixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    uint8_t* p = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
}

void Canvas::blendPixel(int x, int y, Rgb c, double alpha) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    alpha = std::clamp(alpha, 0.0, 1.0);
    uint8_t* p = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
    auto mix = [alpha](uint8_t old, uint8_t add) {
        return static_cast<uint8_t>(std::lround(old * (1 - alpha) + add * alpha));
    };
    p[0] = mix(p[0], c.r);
    p[1] = mix(p[1], c.g);
    p[2] = mix(p[2], c.b);
}

void Canvas::fillRect(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0);
    x1 = std::min(x1, width_), y1 = std::min(y1, height_);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) setPixel(x, y, c);
}

void Canvas::blendRect(int x0, int y0, int x1, int y1, Rgb c, double alpha) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0);
    x1 = std::min(x1, width_), y1 = std::min(y1, height_);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) blendPixel(x, y, c, alpha);
}

void Canvas::rect(int x0, int y0, int x1, int y1, Rgb c) {
    if (x1 <= x0 || y1 <= y0) return;
    fillRect(x0, y0, x1, y0 + 1, c);
    fillRect(x0, y1 - 1, x1, y1, c);
    fillRect(x0, y0, x0 + 1, y1, c);
    fillRect(x1 - 1, y0, x1, y1, c);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness, int dash) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
    // Clamp far-off coordinates so a wild value cannot make the loop below run for ever.
    const double lim = 4.0 * kMaxSide;
    x0 = std::clamp(x0, -lim, lim), x1 = std::clamp(x1, -lim, lim);
    y0 = std::clamp(y0, -lim, lim), y1 = std::clamp(y1, -lim, lim);
    thickness = std::max(thickness, 1);
    const double dx = x1 - x0, dy = y1 - y0;
    const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::abs(dx), std::abs(dy)))));
    const int lo = -(thickness - 1) / 2, hi = thickness / 2;
    for (int i = 0; i <= steps; ++i) {
        if (dash > 0 && (i / dash) % 2 == 1) continue;
        const int x = static_cast<int>(std::lround(x0 + dx * i / steps));
        const int y = static_cast<int>(std::lround(y0 + dy * i / steps));
        fillRect(x + lo, y + lo, x + hi + 1, y + hi + 1, c);
    }
}

void Canvas::circle(int cx, int cy, int radius, Rgb c, bool filled) {
    radius = std::clamp(radius, 0, kMaxSide);
    const double rOut = radius + 0.5, rIn = radius - 0.5;
    for (int y = -radius; y <= radius; ++y)
        for (int x = -radius; x <= radius; ++x) {
            const double d = std::sqrt(double(x) * x + double(y) * y);
            if (d <= rOut && (filled || d >= rIn)) setPixel(cx + x, cy + y, c);
        }
}

int Canvas::textWidth(const std::string& s, int scale) {
    if (s.empty()) return 0;
    return (static_cast<int>(s.size()) * kCellW - 1) * std::max(scale, 1);
}

int Canvas::textHeight(int scale) { return kGlyphRows * std::max(scale, 1); }

void Canvas::text(int x, int y, const std::string& s, Rgb c, int scale) {
    scale = std::max(scale, 1);
    for (size_t i = 0; i < s.size(); ++i) {
        const Glyph& g = glyphFor(s[i]);
        const int gx = x + static_cast<int>(i) * kCellW * scale;
        if (gx > width_) break;
        for (int r = 0; r < kGlyphRows; ++r)
            for (int col = 0; col < kGlyphW; ++col)
                if (g.rows[r][col] == '#')
                    fillRect(gx + col * scale, y + r * scale, gx + (col + 1) * scale, y + (r + 1) * scale, c);
    }
}

void Canvas::textVertical(int x, int y, const std::string& s, Rgb c, int scale) {
    scale = std::max(scale, 1);
    const int len = textWidth(s, scale);
    // Glyph pixel (u, v) of horizontal text maps to (x + v, y + len - 1 - u): 90° anticlockwise.
    for (size_t i = 0; i < s.size(); ++i) {
        const Glyph& g = glyphFor(s[i]);
        const int gu = static_cast<int>(i) * kCellW * scale;
        for (int r = 0; r < kGlyphRows; ++r)
            for (int col = 0; col < kGlyphW; ++col)
                if (g.rows[r][col] == '#') {
                    const int u0 = gu + col * scale;
                    fillRect(x + r * scale, y + len - u0 - scale, x + (r + 1) * scale, y + len - u0, c);
                }
    }
}

void Canvas::blit(const Canvas& other, int x, int y) {
    for (int v = 0; v < other.height(); ++v)
        for (int u = 0; u < other.width(); ++u) setPixel(x + u, y + v, other.pixel(u, v));
}

std::vector<uint8_t> encodePng(const Canvas& canvas) {
    std::vector<uint8_t> out;
    auto append = [](void* context, void* data, int size) {
        auto* bytes = static_cast<std::vector<uint8_t>*>(context);
        const auto* p = static_cast<const uint8_t*>(data);
        bytes->insert(bytes->end(), p, p + size);
    };
    if (!stbi_write_png_to_func(append, &out, canvas.width(), canvas.height(), 3, canvas.rgb().data(),
                                canvas.width() * 3))
        failInput("png", "", "encoding failed");
    return out;
}

void writePng(const std::string& path, const Canvas& canvas) {
    const std::vector<uint8_t> bytes = encodePng(canvas);  // encode first: nothing to undo
    writeFileAtomically(path, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
}

Rgb seriesColour(const std::string& name) {
    if (const SystemInfo* s = findSystem(name)) return {s->rgb[0], s->rgb[1], s->rgb[2]};  // systems.h: one colour per system
    std::string n;
    for (char ch : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    bool post = false;
    for (const char* suffix : {"_postfilter", "-postfilter", "+postfilter", "_pf", "-pf", "+pf"}) {
        const size_t len = std::strlen(suffix);
        if (n.size() > len && n.compare(n.size() - len, len, suffix) == 0) {
            n.resize(n.size() - len);
            post = true;
            break;
        }
    }
    struct Known {
        const char* name;
        Rgb colour;
    };
    // Tableau-10 hues: distinct for colour-blind readers in most pairs, and print well.
    static const Known known[] = {
        {"truth", {40, 40, 40}},    {"groundtruth", {40, 40, 40}}, {"ground_truth", {40, 40, 40}},
        {"gt", {40, 40, 40}},       {"chance", {150, 150, 150}},   {"mfcc", {31, 119, 180}},
        {"ae", {255, 127, 14}},     {"cccae", {44, 160, 44}},      {"fbank", {148, 103, 189}},
        {"f0e", {140, 86, 75}},     {"f0+e", {140, 86, 75}},       {"waveform", {227, 119, 194}},
        {"wave", {227, 119, 194}},  {"w_ae", {255, 127, 14}},      {"w_cccae", {44, 160, 44}},
        {"m_mfcc", {31, 119, 180}}, {"m_ae", {255, 127, 14}},      {"m_cccae", {44, 160, 44}},
    };
    static const Rgb palette[] = {{214, 39, 40}, {188, 189, 34}, {23, 190, 207}, {127, 127, 127},
                                  {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {197, 176, 213}};
    Rgb c{};
    bool found = false;
    for (const Known& k : known)
        if (n == k.name) {
            c = k.colour;
            found = true;
            break;
        }
    if (!found) {
        uint32_t h = 2166136261u;  // FNV-1a: stable across runs and platforms
        for (char ch : n) h = (h ^ static_cast<unsigned char>(ch)) * 16777619u;
        c = palette[h % (sizeof(palette) / sizeof(palette[0]))];
    }
    if (post) c = {static_cast<uint8_t>(c.r * 0.6), static_cast<uint8_t>(c.g * 0.6), static_cast<uint8_t>(c.b * 0.6)};
    return c;
}

Canvas sideBySide(const std::vector<Canvas>& panels, int gap) {
    if (panels.empty()) failInput("sideBySide", "", "no panels");
    gap = std::max(gap, 0);
    long w = 0;
    int h = 0;
    for (const Canvas& p : panels) {
        w += p.width();
        h = std::max(h, p.height());
    }
    w += static_cast<long>(gap) * static_cast<long>(panels.size() - 1);
    if (w > kMaxSide) failInput("sideBySide", "", "combined width " + std::to_string(w) + " is too large");
    Canvas out(static_cast<int>(w), h);
    int x = 0;
    for (const Canvas& p : panels) {
        out.blit(p, x, 0);
        x += p.width() + gap;
    }
    return out;
}

}  // namespace headmotion
