#include "fxaa.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

namespace headmotion::render {

namespace {

// A box of the source picture, read as floats in [0, 1] with clamped bilinear samples; pixel
// (x, y)'s centre is at (x, y).
class BoxImage {
public:
    // The copy lives in this thread's buffers, kept from call to call: a box of a 1280x720 frame
    // is megabytes, and fresh pages for it cost more than the filter.
    BoxImage(const std::vector<uint8_t>& rgba, int width, const FxaaBox& b) : w_(b.width), h_(b.height), rgb_(rgbScratch()), luma_(lumaScratch()) {
        rgb_.resize(std::size_t(w_) * h_ * 4);
        luma_.resize(std::size_t(w_) * h_);
        for (int y = 0; y < h_; ++y) {
            const uint8_t* row = &rgba[(std::size_t(b.y + y) * width + b.x) * 4];
            std::copy_n(row, std::size_t(w_) * 4, &rgb_[std::size_t(y) * w_ * 4]);
            for (int x = 0; x < w_; ++x)  // FXAA's luma (FxaaLuma): green-weighted
                luma_[std::size_t(y) * w_ + x] = (float(row[x * 4]) * 0.299f + float(row[x * 4 + 1]) * 0.587f + float(row[x * 4 + 2]) * 0.114f) / 255.0f;
        }
    }
    int width() const { return w_; }
    int height() const { return h_; }
    const float* lumaRow(int y) const { return &luma_[std::size_t(std::clamp(y, 0, h_ - 1)) * w_]; }
    float luma(int x, int y) const { return luma_[std::size_t(std::clamp(y, 0, h_ - 1)) * w_ + std::clamp(x, 0, w_ - 1)]; }
    float lumaAt(float x, float y) const {
        // Inside the box (the edge search mostly is), the same bilinear sum without the clamps.
        const float fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
        const int ix = int(fx), iy = int(fy);
        if (ix >= 0 && iy >= 0 && ix + 1 < w_ && iy + 1 < h_) {
            const float* p = &luma_[std::size_t(iy) * w_ + ix];
            const float top = p[0] * (1 - ax) + p[1] * ax;
            const float bottom = p[w_] * (1 - ax) + p[w_ + 1] * ax;
            return top * (1 - ay) + bottom * ay;
        }
        return sample(x, y, [&](int xi, int yi) { return luma(xi, yi); });
    }
    std::array<float, 3> rgbAt(float x, float y) const {
        std::array<float, 3> out{};
        for (int k = 0; k < 3; ++k) out[std::size_t(k)] = sample(x, y, [&](int xi, int yi) { return channel(xi, yi, k); });
        return out;
    }

private:
    float channel(int x, int y, int k) const {
        return float(rgb_[(std::size_t(std::clamp(y, 0, h_ - 1)) * w_ + std::clamp(x, 0, w_ - 1)) * 4 + k]) / 255.0f;
    }
    template <class F>
    static float sample(float x, float y, F value) {
        const float fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
        const int ix = int(fx), iy = int(fy);
        const float top = value(ix, iy) * (1 - ax) + value(ix + 1, iy) * ax;
        const float bottom = value(ix, iy + 1) * (1 - ax) + value(ix + 1, iy + 1) * ax;
        return top * (1 - ay) + bottom * ay;
    }
    static std::vector<uint8_t>& rgbScratch() {
        thread_local std::vector<uint8_t> v;
        return v;
    }
    static std::vector<float>& lumaScratch() {
        thread_local std::vector<float> v;
        return v;
    }
    int w_, h_;
    std::vector<uint8_t>& rgb_;  // the box as it was before the filter
    std::vector<float>& luma_;
};

constexpr std::array<float, 5> kSteps = {1.0f, 1.5f, 2.0f, 4.0f, 12.0f};  // preset 12's search steps

// FXAA 3.11's FxaaPixelShader (quality path) for pixel (x, y) of the box.
std::array<float, 3> fxaaPixel(const BoxImage& im, int x, int y, const FxaaOptions& o) {
    const float lumaM = im.luma(x, y), lumaS = im.luma(x, y + 1), lumaE = im.luma(x + 1, y), lumaN = im.luma(x, y - 1),
                lumaW = im.luma(x - 1, y);
    const float maxSM = std::max(lumaS, lumaM), minSM = std::min(lumaS, lumaM);
    const float maxESM = std::max(lumaE, maxSM), minESM = std::min(lumaE, minSM);
    const float maxWN = std::max(lumaN, lumaW), minWN = std::min(lumaN, lumaW);
    const float rangeMax = std::max(maxWN, maxESM), rangeMin = std::min(minWN, minESM);
    const float range = rangeMax - rangeMin;
    if (range < std::max(o.edgeThresholdMin, rangeMax * o.edgeThreshold)) return {-1.0f, 0.0f, 0.0f};  // not an edge: kept

    const float lumaNW = im.luma(x - 1, y - 1), lumaSE = im.luma(x + 1, y + 1), lumaNE = im.luma(x + 1, y - 1), lumaSW = im.luma(x - 1, y + 1);
    const float lumaNS = lumaN + lumaS, lumaWE = lumaW + lumaE;
    const float subpixRcpRange = 1.0f / range;
    const float subpixNSWE = lumaNS + lumaWE;
    const float edgeHorz1 = -2.0f * lumaM + lumaNS, edgeVert1 = -2.0f * lumaM + lumaWE;
    const float lumaNESE = lumaNE + lumaSE, lumaNWNE = lumaNW + lumaNE;
    const float edgeHorz2 = -2.0f * lumaE + lumaNESE, edgeVert2 = -2.0f * lumaN + lumaNWNE;
    const float lumaNWSW = lumaNW + lumaSW, lumaSWSE = lumaSW + lumaSE;
    const float edgeHorz4 = std::abs(edgeHorz1) * 2.0f + std::abs(edgeHorz2), edgeVert4 = std::abs(edgeVert1) * 2.0f + std::abs(edgeVert2);
    const float edgeHorz3 = -2.0f * lumaW + lumaNWSW, edgeVert3 = -2.0f * lumaS + lumaSWSE;
    const float edgeHorz = std::abs(edgeHorz3) + edgeHorz4, edgeVert = std::abs(edgeVert3) + edgeVert4;
    const float subpixNWSWNESE = lumaNWSW + lumaNESE;
    const bool horzSpan = edgeHorz >= edgeVert;
    const float subpixA = subpixNSWE * 2.0f + subpixNWSWNESE;
    float lumaNear = horzSpan ? lumaN : lumaW, lumaFar = horzSpan ? lumaS : lumaE;  // the two neighbours across the edge
    float lengthSign = 1.0f;
    const float subpixB = subpixA * (1.0f / 12.0f) - lumaM;
    const float gradientN = lumaNear - lumaM, gradientS = lumaFar - lumaM;
    float lumaNN = lumaNear + lumaM;
    const float lumaSS = lumaFar + lumaM;
    const bool pairN = std::abs(gradientN) >= std::abs(gradientS);
    const float gradient = std::max(std::abs(gradientN), std::abs(gradientS));
    if (pairN) lengthSign = -lengthSign;
    const float subpixC = std::clamp(std::abs(subpixB) * subpixRcpRange, 0.0f, 1.0f);

    // Walk along the edge (at the half-pixel between M and the neighbour across it) both ways.
    float bx = float(x), by = float(y);
    (horzSpan ? by : bx) += lengthSign * 0.5f;
    const float ox = horzSpan ? 1.0f : 0.0f, oy = horzSpan ? 0.0f : 1.0f;
    float nx = bx - ox * kSteps[0], ny = by - oy * kSteps[0], px = bx + ox * kSteps[0], py = by + oy * kSteps[0];
    const float subpixD = -2.0f * subpixC + 3.0f, subpixE = subpixC * subpixC;
    float lumaEndN = im.lumaAt(nx, ny), lumaEndP = im.lumaAt(px, py);
    if (!pairN) lumaNN = lumaSS;
    const float gradientScaled = gradient * 0.25f;
    const float lumaMM = lumaM - lumaNN * 0.5f;
    const float subpixF = subpixD * subpixE;
    const bool lumaMLTZero = lumaMM < 0.0f;
    lumaEndN -= lumaNN * 0.5f;
    lumaEndP -= lumaNN * 0.5f;
    bool doneN = std::abs(lumaEndN) >= gradientScaled, doneP = std::abs(lumaEndP) >= gradientScaled;
    if (!doneN) nx -= ox * kSteps[1], ny -= oy * kSteps[1];
    if (!doneP) px += ox * kSteps[1], py += oy * kSteps[1];
    for (std::size_t step = 2; step < kSteps.size() && !(doneN && doneP); ++step) {
        if (!doneN) lumaEndN = im.lumaAt(nx, ny) - lumaNN * 0.5f;
        if (!doneP) lumaEndP = im.lumaAt(px, py) - lumaNN * 0.5f;
        doneN = std::abs(lumaEndN) >= gradientScaled;
        doneP = std::abs(lumaEndP) >= gradientScaled;
        if (!doneN) nx -= ox * kSteps[step], ny -= oy * kSteps[step];
        if (!doneP) px += ox * kSteps[step], py += oy * kSteps[step];
    }
    const float dstN = horzSpan ? float(x) - nx : float(y) - ny, dstP = horzSpan ? px - float(x) : py - float(y);
    const bool goodSpanN = (lumaEndN < 0.0f) != lumaMLTZero, goodSpanP = (lumaEndP < 0.0f) != lumaMLTZero;
    const float spanLength = dstP + dstN;
    const bool dstNLess = dstN < dstP;
    const float dst = std::min(dstN, dstP);
    const bool goodSpan = dstNLess ? goodSpanN : goodSpanP;
    const float subpixG = subpixF * subpixF;
    const float pixelOffset = dst * (-1.0f / spanLength) + 0.5f;
    const float subpixH = subpixG * o.subpix;
    const float pixelOffsetGood = goodSpan ? pixelOffset : 0.0f;
    const float pixelOffsetSubpix = std::max(pixelOffsetGood, subpixH);
    float mx = float(x), my = float(y);
    (horzSpan ? my : mx) += pixelOffsetSubpix * lengthSign;
    return im.rgbAt(mx, my);
}

}  // namespace

void fxaa(std::vector<uint8_t>& rgba, int width, int height, const std::vector<FxaaBox>& boxes, const FxaaOptions& options) {
    for (FxaaBox b : boxes) {
        const int x1 = std::min(width, b.x + b.width), y1 = std::min(height, b.y + b.height);
        b.x = std::max(0, b.x), b.y = std::max(0, b.y);
        b.width = x1 - b.x, b.height = y1 - b.y;
        if (b.width < 3 || b.height < 3) continue;
        const BoxImage im(rgba, width, b);  // every pixel reads the box as it was before the filter
        // Rows are written apart and read only the copy: any split of them gives the same bytes.
        auto rows = [&](int from, int to) {
            for (int y = from; y < to; ++y) {
                const float *up = im.lumaRow(y - 1), *row = im.lumaRow(y), *down = im.lumaRow(y + 1);
                for (int x = 0; x < b.width; ++x) {
                    // Most pixels are no edge: fxaaPixel's first test, with the same arithmetic,
                    // read straight from the rows away from the box's sides.
                    if (x > 0 && x + 1 < b.width) {
                        const float lumaM = row[x], lumaS = down[x], lumaE = row[x + 1], lumaN = up[x], lumaW = row[x - 1];
                        const float rangeMax = std::max(std::max(lumaN, lumaW), std::max(lumaE, std::max(lumaS, lumaM)));
                        const float rangeMin = std::min(std::min(lumaN, lumaW), std::min(lumaE, std::min(lumaS, lumaM)));
                        if (rangeMax - rangeMin < std::max(options.edgeThresholdMin, rangeMax * options.edgeThreshold)) continue;
                    }
                    const std::array<float, 3> c = fxaaPixel(im, x, y, options);
                    if (c[0] < 0) continue;
                    uint8_t* p = &rgba[(std::size_t(b.y + y) * width + (b.x + x)) * 4];
                    for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(std::clamp(c[std::size_t(k)], 0.0f, 1.0f) * 255.0f));
                }
            }
        };
        const int threads = std::clamp(options.threads, 1, std::max(1, b.height / 16));
        std::vector<std::thread> others;
        for (int t = 1; t < threads; ++t) others.emplace_back(rows, b.height * t / threads, b.height * (t + 1) / threads);
        rows(0, b.height / threads);
        for (std::thread& t : others) t.join();
    }
}

}  // namespace headmotion::render
