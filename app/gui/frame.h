// One frame of the GUI's picture, the same for the window (GLFW) and for the headless
// `headmotion screenshot` (EGL or OSMesa): the heads in the top 58 % (drawn into a HeadsTarget),
// their labels, and the panel below (controls, timeline, plots). Call between ImGui::NewFrame()
// and ImGui::Render(); then FrameCanvas::compose puts the heads' picture and ImGui's together.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app_state.h"
#include "heads_target.h"
#include "heads_view.h"

namespace headmotion::gui {

struct DrawnFrame {
    std::vector<LabelledViewport> heads;  // where each head went (framebuffer pixels, y from the top)
    render::Viewport headsArea;           // the heads' region (empty when there are no heads)
    std::vector<std::pair<std::string, glm::vec3>> poses;  // per head drawn: its system's id and rotation vector
};
// The frame for time t in a fbWidth x fbHeight framebuffer (ImGui's display is fbWidth /
// pixelScale wide): the heads drawn into `target` unless it holds their picture already, the
// labels and the panel into ImGui's frame. `heads` may be null (no head could be loaded): the
// panel is drawn all the same.
DrawnFrame drawFrame(AppState& app, double t, HeadsView* heads, HeadsTarget& target, int fbWidth, int fbHeight, float pixelScale);

// ImGui's dark style with an opaque panel background (the colour ImGui's translucent one shows
// over the window's clear colour). Call once after ImGui::CreateContext().
void applyStyle();

// The head count the level of detail is chosen for (an experiment from --take has none yet).
std::size_t headCount(const AppState& app);
// Loads the head of `look` with a level of detail for the session's head count (look.lod > 0
// forces one); an error goes to the window's messages.
std::unique_ptr<HeadsView> openHeads(AppState& app, const HeadLook& look);

}  // namespace headmotion::gui
