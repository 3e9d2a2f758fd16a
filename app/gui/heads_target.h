// Where the heads are drawn: a framebuffer the size of the heads' region only, resolved into a
// kept single-sampled picture that the frame then copies into the window. How its edges are
// smoothed is render::AntiAliasing, resolved against the GL renderer (resolveAntiAliasing):
// 4x MSAA, or FXAA on the CPU over the heads' boxes (render::fxaa, the filter `render` and
// `mushra` use), or none. The window itself has no multisampling (llvmpipe's cost of clearing,
// drawing ImGui into and resolving a full-window MSAA buffer was ~40 ms a frame at 1600x900).
//
// Only the heads' boxes are kept (resolved when multisampled, filtered for FXAA) and copied;
// the rest of the region is the background colour, cleared: at 1600x900 with 4 heads the
// whole-region resolve was 7 ms of CPU a frame, and the whole-region copy 5.5 ms.
//
// The kept picture is reused while the heads look the same (`holds`): paused, or while the
// experiment trains, the heads cost nothing; `version` counts the pictures made.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "anti_aliasing.h"
#include "renderer.h"

namespace headmotion::gui {

class HeadsTarget {
public:
    explicit HeadsTarget(render::AntiAliasing requested = render::AntiAliasing::kAuto) : requested_(requested) {}
    HeadsTarget(const HeadsTarget&) = delete;
    HeadsTarget& operator=(const HeadsTarget&) = delete;
    ~HeadsTarget();

    // True when the kept picture was drawn from exactly `key` (see HeadsView::Picture::key).
    bool holds(const std::vector<float>& key) const { return valid_ && key == key_; }
    // Binds a width x height framebuffer (re-made when the size changes) and clears it to
    // `background`, for a new picture of `key`.
    void begin(int width, int height, std::vector<float> key, const glm::vec3& background);
    // Resolves what was drawn inside `boxes` (y from the top) into the kept picture (the rest of
    // it is the background) and flushes, so the GL can draw it while the caller goes on.
    void finish(const std::vector<render::Viewport>& boxes);
    // Puts the kept picture into `destination` (the window's framebuffer 0, or an offscreen
    // one; fbHeight tall) at `area` (y from the top): the background, and the heads' boxes copied
    // (filtered first when the anti-aliasing is FXAA and they are not yet). Leaves the scissor
    // test off.
    void present(const render::Viewport& area, int fbHeight, unsigned destination = 0);
    bool valid() const { return valid_; }
    std::uint64_t version() const { return version_; }
    // What is used (known once a GL context is current: the first begin resolves `auto`).
    render::AntiAliasing antiAliasing() const;
    std::string antiAliasingLine() const;  // "anti-aliasing: fxaa (auto: software GL '...')"

private:
    render::AntiAliasing requested_;
    mutable render::AntiAliasing resolved_ = render::AntiAliasing::kAuto;  // kAuto: not yet resolved
    mutable std::string renderer_;
    std::unique_ptr<render::OffscreenTarget> target_;
    std::vector<float> key_;
    bool valid_ = false;
    std::uint64_t version_ = 0;
    unsigned picture_ = 0;                 // the framebuffer holding the kept picture's boxes
    std::vector<render::Viewport> boxes_;  // the heads' boxes, clipped (y from the top)
    glm::vec3 background_{0.0f};           // everywhere else
    bool unfiltered_ = false;              // FXAA: the boxes are still to filter
    // FXAA: each box read back, filtered, and uploaded to this texture at its place.
    void filter();
    std::vector<std::vector<std::uint8_t>> filterBoxes_;
    unsigned filterTexture_ = 0, filterFbo_ = 0;
    int filterWidth_ = 0, filterHeight_ = 0;
};

}  // namespace headmotion::gui
