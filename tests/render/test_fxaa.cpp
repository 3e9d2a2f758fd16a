// FXAA on the CPU (app/render/fxaa.h) against a real reference: a disk's silhouette drawn
// supersampled 4x4 (its coverage per pixel). The filter blends the edge pixels with the
// background as coverage does (the share of blended edge pixels near the reference's, far from
// a hard edge's), brings the picture closer to the reference, and leaves flat areas and pixels
// outside its boxes untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <vector>

#include "fxaa.h"

using namespace headmotion::render;

namespace {

constexpr int kSize = 96;
const uint8_t kBackground[3] = {41, 43, 48}, kSkin[3] = {230, 200, 180};

// A disk of radius r at (cx, cy), each pixel coloured by its coverage sampled s x s times.
std::vector<uint8_t> disk(int s, double cx = 47.3, double cy = 45.8, double r = 30.2) {
    std::vector<uint8_t> rgba(std::size_t(kSize) * kSize * 4, 255);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            int inside = 0;
            for (int j = 0; j < s; ++j)
                for (int i = 0; i < s; ++i) {
                    const double px = x + (i + 0.5) / s, py = y + (j + 0.5) / s;
                    inside += (px - cx) * (px - cx) + (py - cy) * (py - cy) < r * r;
                }
            const double c = double(inside) / (s * s);
            for (int k = 0; k < 3; ++k) rgba[(std::size_t(y) * kSize + x) * 4 + k] = uint8_t(std::lround(kBackground[k] * (1 - c) + kSkin[k] * c));
        }
    return rgba;
}

double psnr(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    double se = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (i % 4 != 3) se += (double(a[i]) - b[i]) * (double(a[i]) - b[i]), ++n;
    return 10 * std::log10(255.0 * 255.0 / (se / double(n)));
}

// Of the pixels the reference shows partly covered, the share neither background nor disk.
double blendedEdgeShare(const std::vector<uint8_t>& picture, const std::vector<uint8_t>& reference) {
    const std::vector<uint8_t> hard = disk(1);
    int edge = 0, blended = 0;
    for (std::size_t p = 0; p < picture.size(); p += 4) {
        auto is = [&](const std::vector<uint8_t>& im, const uint8_t* c) { return im[p] == c[0] && im[p + 1] == c[1] && im[p + 2] == c[2]; };
        if (is(reference, kBackground) || is(reference, kSkin)) continue;
        ++edge;
        blended += !is(picture, kBackground) && !is(picture, kSkin);
    }
    return edge ? double(blended) / edge : 0;
}

}  // namespace

TEST(Fxaa, SmoothsASilhouetteAsCoverageDoesAndComesCloserToTheReference) {
    const std::vector<uint8_t> reference = disk(4), hard = disk(1);
    std::vector<uint8_t> filtered = hard;
    fxaa(filtered, kSize, kSize, {{0, 0, kSize, kSize}});
    const double hardShare = blendedEdgeShare(hard, reference), filteredShare = blendedEdgeShare(filtered, reference);
    EXPECT_EQ(hardShare, 0.0);
    EXPECT_GT(filteredShare, 0.6) << "FXAA blends most of the silhouette's pixels, as 4x4 coverage does";
    const double hardPsnr = psnr(hard, reference), filteredPsnr = psnr(filtered, reference);
    const std::vector<uint8_t> four = disk(2);  // 4 samples a pixel, as 4x MSAA takes on an edge
    const double fourShare = blendedEdgeShare(four, reference), fourPsnr = psnr(four, reference);
    std::printf("blended edge pixels: none %.2f, FXAA %.2f, 2x2 samples %.2f; PSNR against 4x4: none %.1f dB, FXAA %.1f dB, 2x2 %.1f dB\n",
                hardShare, filteredShare, fourShare, hardPsnr, filteredPsnr, fourPsnr);
    // Measured: none 0.00, FXAA 1.00, 2x2 samples 0.68 (PSNR 31.8, 35.9 and 40.6 dB).
    EXPECT_LT(std::abs(filteredShare - fourShare), 0.5 * std::abs(filteredShare - hardShare)) << "nearer 4 samples' share than a hard edge's";
    EXPECT_GT(filteredPsnr, hardPsnr + 2.0) << "hard " << hardPsnr << " dB, filtered " << filteredPsnr << " dB";
    // Flat areas (the disk's centre, the background's corner) are left exactly as they were.
    for (const auto& [x, y] : {std::pair{47, 46}, std::pair{2, 2}, std::pair{93, 93}})
        for (int k = 0; k < 4; ++k) EXPECT_EQ(filtered[(std::size_t(y) * kSize + x) * 4 + k], hard[(std::size_t(y) * kSize + x) * 4 + k]);
}

TEST(Fxaa, OnlyTheBoxesChangeAndTheSameInputGivesTheSameBytes) {
    const std::vector<uint8_t> hard = disk(1);
    std::vector<uint8_t> a = hard, b = hard;
    const FxaaBox box{10, 12, 40, 30};
    fxaa(a, kSize, kSize, {box});
    fxaa(b, kSize, kSize, {box});
    EXPECT_EQ(a, b);
    for (int threads : {2, 3, 7}) {  // the rows shared among threads: the same bytes
        std::vector<uint8_t> t = hard;
        FxaaOptions o;
        o.threads = threads;
        fxaa(t, kSize, kSize, {{0, 0, kSize, kSize}, box}, o);
        std::vector<uint8_t> one = hard;
        fxaa(one, kSize, kSize, {{0, 0, kSize, kSize}, box});
        EXPECT_EQ(t, one) << threads << " threads";
    }
    bool changedInside = false;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const bool inside = x >= box.x && x < box.x + box.width && y >= box.y && y < box.y + box.height;
            for (int k = 0; k < 4; ++k) {
                const std::size_t i = (std::size_t(y) * kSize + x) * 4 + k;
                if (!inside) ASSERT_EQ(a[i], hard[i]) << x << "," << y;
                else changedInside |= a[i] != hard[i];
            }
        }
    EXPECT_TRUE(changedInside);
    // A box off the picture, or too small to filter, changes nothing.
    std::vector<uint8_t> c = hard;
    fxaa(c, kSize, kSize, {{-50, -50, 20, 20}, {200, 0, 10, 10}, {5, 5, 2, 2}});
    EXPECT_EQ(c, hard);
}
