// The heads, one per visible system, tiled with gridLayout into a region of the window and
// drawn straight into the window's framebuffer, labelled with ImGui text. Mouse drag over the
// region orbits the shared camera, right-drag pans, the wheel zooms; each head is framed by its
// headBounds (a full-body avatar shows its head).
#pragma once
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app_state.h"
#include "blinks.h"
#include "head_model.h"
#include "renderer.h"

namespace headmotion::gui {

struct LabelledViewport {
    std::string id;             // the system's id (systems.h)
    std::string name;           // its paper name
    std::string detail;         // Table 2's numbers for the shown split and take, or ""
    unsigned colour = 0xffffffff;  // the system's colour (ImGui packed)
    render::Viewport viewport;  // pixels, y from the top of the framebuffer
};

// What the heads are drawn as: the model, its detail, the jaw's morph target and the blinks.
struct HeadLook {
    std::string path;             // empty: the default head (render::defaultHeadPath)
    double lod = -1;              // triangle ratio; < 0: chosen from the number of heads (openHeads)
    std::string jawMorph;         // empty: found by name (render::LoadOptions::jawMorph)
    render::BlinkOptions blinks;  // on the take's time axis, as in `render` and `mushra`
};

class HeadsView {
public:
    // Loads look.path (InputError on a bad file) simplified to `detail` and uploads it; needs the
    // GL context current.
    HeadsView(const HeadLook& look, double detail);

    // The visible heads at time t tiled into region `area`, and where each goes.
    struct Picture {
        std::vector<render::HeadInstance> heads;
        std::vector<LabelledViewport> labels;
        std::vector<render::Viewport> boxes;  // per head: where its pixels can be (headScreenRect)
        std::vector<float> key;  // every number the picture depends on: equal keys, equal pictures
    };
    Picture layout(const AppState& app, double t, const render::Viewport& area) const;
    // Draws it into the bound framebuffer, `fbHeight` tall, already cleared to kBackground.
    void draw(const Picture& picture, int fbHeight);
    static constexpr glm::vec3 kBackground{0.16f, 0.17f, 0.19f};
    // The cells the visible heads are tiled into inside `area`.
    static std::vector<render::Viewport> cells(const AppState& app, const render::Viewport& area);
    // The camera of a head in `cell`: frameHead on the head's bounds with the orbit, zoom and pan.
    static render::Camera camera(const render::Bounds& head, const OrbitCamera& orbit, const render::Viewport& cell);
    // Orbit (drag), pan (right- or middle-drag, or shift+drag; the head follows the pointer in
    // cells `cellHeight` framebuffer pixels tall) and zoom (wheel) from ImGui's mouse state when
    // the pointer is over `area` (framebuffer pixels; ImGui's are divided by pixelScale).
    static void handleMouse(OrbitCamera& camera, const render::Viewport& area, int cellHeight, float pixelScale);
    // The names (and numbers) over each head, in window coordinates (framebuffer pixels / pixelScale),
    // each inside its own cell (labelLines), so labels never overlap.
    static void drawLabels(const std::vector<LabelledViewport>& heads, float pixelScale);
    // A label as the lines drawn in `width` (window units), measured by `measure`: the name, then
    // the detail whole when it fits, else its parts (split at runs of three spaces) one a line,
    // and any line still too wide cut with "..".
    static std::vector<std::string> labelLines(const LabelledViewport& head, float width, const std::function<float(const std::string&)>& measure);
    // Where drawLabels puts the label's text (window units): x, y, width, height.
    static std::array<float, 4> labelRect(const LabelledViewport& head, float pixelScale);
    // How the head opens its mouth and blinks: render::jawDescription, render::blinkDescription.
    std::vector<std::string> features() const;

private:
    render::HeadModel model_;  // simplified for speed; its headBounds are the full model's
    render::BlinkSchedule blinks_;
    std::unique_ptr<render::HeadRenderer> renderer_;
};

}  // namespace headmotion::gui
