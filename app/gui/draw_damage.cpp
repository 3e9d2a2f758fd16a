#include "draw_damage.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace headmotion::gui {

namespace {

using render::Viewport;

// FNV-1a over 32-bit words (every field hashed is a multiple of 4 bytes): a triangle's key in
// about 20 multiplies, where a byte at a time was the frame loop's largest cost after the heads.
struct WordHash {
    std::uint64_t h = 1469598103934665603ull;
    void add(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i + 4 <= n; i += 4) {
            std::uint32_t w;
            std::memcpy(&w, p + i, 4);
            h = (h ^ w) * 1099511628211ull;
        }
    }
    template <class T>
    void add(const T& v) {
        static_assert(sizeof v % 4 == 0);
        add(&v, sizeof v);
    }
};

long long area(const Viewport& r) { return (long long)r.width * r.height; }

Viewport unite(const Viewport& a, const Viewport& b) {
    const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
    const int x1 = std::max(a.x + a.width, b.x + b.width), y1 = std::max(a.y + a.height, b.y + b.height);
    return {x0, y0, x1 - x0, y1 - y0};
}

bool near(const Viewport& a, const Viewport& b, int slack) {
    return a.x <= b.x + b.width + slack && b.x <= a.x + a.width + slack && a.y <= b.y + b.height + slack && b.y <= a.y + a.height + slack;
}

}  // namespace

std::vector<Viewport> DrawDamage::merge(std::vector<Viewport> boxes, int most, int slack) {
    std::vector<Viewport> out;
    for (const Viewport& b : boxes) {
        if (b.width <= 0 || b.height <= 0) continue;
        out.push_back(b);
        // The new box may join one already there, and the grown one the next, and so on.
        for (bool joined = true; joined;) {
            joined = false;
            for (std::size_t i = 0; i + 1 < out.size(); ++i)
                if (near(out[i], out.back(), slack)) {
                    out[i] = unite(out[i], out.back());
                    std::swap(out[i], out.back());
                    out.erase(out.begin() + long(i));
                    joined = true;
                    break;
                }
        }
    }
    while (int(out.size()) > std::max(1, most)) {
        std::size_t bi = 0, bj = 1;
        long long best = std::numeric_limits<long long>::max();
        for (std::size_t i = 0; i < out.size(); ++i)
            for (std::size_t j = i + 1; j < out.size(); ++j) {
                const long long grown = area(unite(out[i], out[j])) - area(out[i]) - area(out[j]);
                if (grown < best) best = grown, bi = i, bj = j;
            }
        out[bi] = unite(out[bi], out[bj]);
        out.erase(out.begin() + long(bj));
    }
    return out;
}

std::vector<Viewport> DrawDamage::update(const ImDrawData& d) {
    const float sx = d.FramebufferScale.x, sy = d.FramebufferScale.y;
    const int fbWidth = int(std::lround(d.DisplaySize.x * sx)), fbHeight = int(std::lround(d.DisplaySize.y * sy));
    const Viewport full{0, 0, fbWidth, fbHeight};
    now_.clear();
    bool callback = false;
    for (int l = 0; l < d.CmdListsCount; ++l) {
        const ImDrawList& list = *d.CmdLists[l];
        for (const ImDrawCmd& cmd : list.CmdBuffer) {
            if (cmd.UserCallback) {
                callback = true;
                continue;
            }
            const float cx0 = std::max(0.0f, (cmd.ClipRect.x - d.DisplayPos.x) * sx), cy0 = std::max(0.0f, (cmd.ClipRect.y - d.DisplayPos.y) * sy);
            const float cx1 = std::min(float(fbWidth), (cmd.ClipRect.z - d.DisplayPos.x) * sx);
            const float cy1 = std::min(float(fbHeight), (cmd.ClipRect.w - d.DisplayPos.y) * sy);
            if (cx1 <= cx0 || cy1 <= cy0) continue;  // draws nothing
            const std::uintptr_t texture = reinterpret_cast<std::uintptr_t>(cmd.TextureId);
            for (unsigned e = 0; e + 2 < cmd.ElemCount; e += 3) {
                WordHash h;
                h.add(l);
                h.add(texture);
                h.add(cmd.ClipRect);
                float x0 = cx1, y0 = cy1, x1 = cx0, y1 = cy0;
                for (unsigned k = 0; k < 3; ++k) {
                    const ImDrawVert& v = list.VtxBuffer[int(list.IdxBuffer[int(cmd.IdxOffset + e + k)] + cmd.VtxOffset)];
                    h.add(v.pos);
                    h.add(v.uv);
                    h.add(v.col);
                    const float x = (v.pos.x - d.DisplayPos.x) * sx, y = (v.pos.y - d.DisplayPos.y) * sy;
                    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
                }
                // Clipped, and a pixel wider each way for the rasteriser's coverage of the edges.
                const int ix0 = std::max(0, int(std::floor(std::max(x0, cx0))) - 1), iy0 = std::max(0, int(std::floor(std::max(y0, cy0))) - 1);
                const int ix1 = std::min(fbWidth, int(std::ceil(std::min(x1, cx1))) + 1);
                const int iy1 = std::min(fbHeight, int(std::ceil(std::min(y1, cy1))) + 1);
                if (ix1 <= ix0 || iy1 <= iy0) continue;
                now_.push_back({h.h, {ix0, iy0, ix1 - ix0, iy1 - iy0}});
            }
        }
    }
    std::sort(now_.begin(), now_.end());
    std::vector<Viewport> changed;
    const bool sameDisplay = valid_ && width_ == d.DisplaySize.x && height_ == d.DisplaySize.y && scaleX_ == sx && scaleY_ == sy;
    if (!sameDisplay || callback) {
        changed.push_back(full);
    } else {
        // The symmetric difference of two sorted multisets.
        std::size_t i = 0, j = 0;
        while (i < last_.size() || j < now_.size()) {
            if (j == now_.size() || (i < last_.size() && last_[i].key < now_[j].key)) changed.push_back(last_[i++].box);
            else if (i == last_.size() || now_[j].key < last_[i].key) changed.push_back(now_[j++].box);
            else ++i, ++j;
        }
    }
    std::swap(last_, now_);
    valid_ = !callback;
    width_ = d.DisplaySize.x, height_ = d.DisplaySize.y, scaleX_ = sx, scaleY_ = sy;
    return merge(std::move(changed), kMostRects);
}

}  // namespace headmotion::gui
