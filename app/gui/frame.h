// One frame of the GUI's picture, the same for the window (GLFW) and for the headless
// `headmotion screenshot` (EGL or OSMesa): the heads in the top 58 % (an MSAA target resolved into the
// destination framebuffer), their labels, and the panel below (controls, timeline, plots).
// Call between ImGui::NewFrame() and ImGui::Render().
#pragma once
#include <memory>
#include <vector>

#include "app_state.h"
#include "heads_target.h"
#include "heads_view.h"

namespace headmotion::gui {

// Draws the frame for time t into `framebuffer` (fbWidth x fbHeight pixels; ImGui's display is
// fbWidth / pixelScale wide) and returns where each head went (y from the top). `heads` may be
// null (no head could be loaded): the panel is drawn all the same.
std::vector<LabelledViewport> drawFrame(AppState& app, double t, HeadsView* heads, HeadsTarget& target, int fbWidth,
                                        int fbHeight, float pixelScale, unsigned framebuffer = 0);

// ImGui's dark style with an opaque panel background (the colour ImGui's translucent one shows
// over the window's clear colour), so drawFrame need not clear what the panel covers. Call once
// after ImGui::CreateContext().
void applyStyle();

// The head count the level of detail is chosen for (an experiment from --take has none yet).
std::size_t headCount(const AppState& app);
// Loads the head of `look` with a level of detail for the session's head count (look.lod > 0
// forces one); an error goes to the window's messages.
std::unique_ptr<HeadsView> openHeads(AppState& app, const HeadLook& look);

}  // namespace headmotion::gui
