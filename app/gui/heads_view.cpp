#include "heads_view.h"

#include <algorithm>

#include <imgui.h>

#include "compose.h"

namespace headmotion::gui {

HeadsView::HeadsView(const std::string& headPath, double lod) {
    const render::HeadModel full = render::loadHeadModel(headPath);
    model_ = lod < 1.0 ? render::simplifyHead(full, float(lod)) : full;
    renderer_ = std::make_unique<render::HeadRenderer>(model_, render::shaderDirectory());
}

std::vector<LabelledViewport> HeadsView::draw(const AppState& app, double t, const render::Viewport& area, int fbHeight) {
    std::vector<const SystemTrack*> shown;
    for (const SystemTrack& s : app.session.systems)
        if (s.visible) shown.push_back(&s);
    std::vector<LabelledViewport> out;
    if (shown.empty() || area.width < 8 || area.height < 8) return out;
    const std::vector<render::Viewport> cells = render::gridLayout(int(shown.size()), area.width, area.height);
    std::vector<render::HeadInstance> heads(shown.size());
    const float jaw = app.session.jawAt(t);
    for (std::size_t i = 0; i < shown.size(); ++i) {
        render::Viewport v = cells[i];
        v.x += area.x;
        v.y += area.y;
        heads[i].viewport = v;
        heads[i].camera = render::frameHead(model_.bounds, float(v.width) / float(v.height), app.camera.yaw, app.camera.pitch,
                                            app.camera.zoom);
        heads[i].pose.rotvec = shown[i]->clip.sample(t) * app.gain;
        heads[i].pose.jawOpen = jaw;
        out.push_back({shown[i]->clip.name, v});
    }
    renderer_->draw(heads, fbHeight);
    return out;
}

void HeadsView::handleMouse(OrbitCamera& camera, const render::Viewport& area, float pixelScale) {
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureMouse) return;
    const ImVec2 m(io.MousePos.x * pixelScale, io.MousePos.y * pixelScale);
    const bool over = m.x >= area.x && m.x < area.x + area.width && m.y >= area.y && m.y < area.y + area.height;
    if (!over) return;
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
        camera.yaw -= io.MouseDelta.x * 0.01f;
        camera.pitch = std::clamp(camera.pitch + io.MouseDelta.y * 0.01f, -1.4f, 1.4f);
    }
    if (io.MouseWheel != 0.0f) camera.zoom = std::clamp(camera.zoom * (1.0f + 0.1f * io.MouseWheel), 0.3f, 6.0f);
}

void HeadsView::drawLabels(const std::vector<LabelledViewport>& heads, float pixelScale) {
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    for (const LabelledViewport& h : heads) {
        const ImVec2 p(float(h.viewport.x) / pixelScale + 8, float(h.viewport.y) / pixelScale + 6);
        draw->AddText(ImVec2(p.x + 1, p.y + 1), IM_COL32(0, 0, 0, 220), h.name.c_str());
        draw->AddText(p, IM_COL32(255, 255, 255, 255), h.name.c_str());
    }
}

}  // namespace headmotion::gui
