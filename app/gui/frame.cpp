#include "frame.h"

#include <algorithm>
#include <exception>

#include <imgui.h>

#include "assets.h"
#include "gl.h"
#include "panels.h"

namespace headmotion::gui {

namespace {

// The panel under the heads: controls on the left, timeline and plots on the right.
void drawPanel(AppState& app, double t, float top, const ImVec2& window) {
    const float status = statusLineHeight();
    ImGui::SetNextWindowPos(ImVec2(0, window.y - status));
    ImGui::SetNextWindowSize(ImVec2(window.x, status));
    ImGui::Begin("status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    drawStatusLine(app);
    ImGui::End();
    ImGui::SetNextWindowPos(ImVec2(0, top));
    ImGui::SetNextWindowSize(ImVec2(window.x, window.y - top - status));
    ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    // The panel's two splitters: its top edge (the heads' share of the window) and the edge
    // between the controls and the plots, each dragged with the mouse.
    const ImVec2 panelStart = ImGui::GetCursorPos();
    ImGui::SetCursorPos(ImVec2(0, 0));
    ImGui::InvisibleButton("##heads-split", ImVec2(window.x, ImGui::GetStyle().WindowPadding.y));
    if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeNS);
    if (ImGui::IsItemActive()) app.layout.headsShare = std::clamp(app.layout.headsShare + ImGui::GetIO().MouseDelta.y / window.y, 0.2f, 0.85f);
    ImGui::SetCursorPos(panelStart);
    if (app.layout.controlsWidth <= 0) app.layout.controlsWidth = std::min(420.0f, window.x * 0.3f);
    app.layout.controlsWidth = std::clamp(app.layout.controlsWidth, 200.0f, std::max(200.0f, window.x - 300.0f));
    ImGui::BeginChild("controls", ImVec2(app.layout.controlsWidth, 0), false);
    drawControls(app);
    ImGui::EndChild();
    ImGui::SameLine(0, 0);
    ImGui::InvisibleButton("##controls-split", ImVec2(8, ImGui::GetContentRegionAvail().y));
    if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
    if (ImGui::IsItemActive()) app.layout.controlsWidth += ImGui::GetIO().MouseDelta.x;
    ImGui::SameLine(0, 0);
    ImGui::BeginChild("plots", ImVec2(0, 0), false);
    drawTimeline(app, t);
    const float half = ImGui::GetContentRegionAvail().x * 0.5f - 4;
    ImGui::BeginChild("sd", ImVec2(half, 0), false, ImGuiWindowFlags_NoScrollbar);
    drawSdPlot(app.session);
    ImGui::EndChild();
    ImGui::SameLine();
    ImGui::BeginChild("cca", ImVec2(0, 0), false, ImGuiWindowFlags_NoScrollbar);
    drawCcaPlot(app.session, t);
    ImGui::EndChild();
    ImGui::EndChild();
    ImGui::End();
    drawHelp(app);
}

}  // namespace

void applyStyle() {
    ImGui::StyleColorsDark();
    // 0.94 of the dark style's 0.06 grey over the former 0.10 clear.
    ImGui::GetStyle().Colors[ImGuiCol_WindowBg] = ImVec4(0.0624f, 0.0624f, 0.063f, 1.0f);
}

DrawnFrame drawFrame(AppState& app, double t, HeadsView* heads, HeadsTarget& target, int fbWidth, int fbHeight, float pixelScale) {
    DrawnFrame drawn;
    drawn.headsArea = render::Viewport{0, 0, fbWidth, int(float(fbHeight) * app.layout.headsShare)};
    const render::Viewport& area = drawn.headsArea;
    const std::vector<render::Viewport> cells = HeadsView::cells(app, area);
    HeadsView::handleMouse(app.camera, area, cells.empty() ? 0 : cells.front().height, pixelScale);
    if (heads && area.width > 0 && area.height > 0) {
        HeadsView::Picture picture = heads->layout(app, t, render::Viewport{0, 0, area.width, area.height});
        if (!target.holds(picture.key)) {  // paused or training: the same picture as last frame
            target.begin(area.width, area.height, picture.key, HeadsView::kBackground);
            heads->draw(picture, area.height);
            target.finish(picture.boxes);
        }
        for (std::size_t i = 0; i < picture.heads.size(); ++i) drawn.poses.emplace_back(picture.labels[i].id, picture.heads[i].pose.rotvec);
        drawn.heads = std::move(picture.labels);
        for (LabelledViewport& h : drawn.heads) h.viewport.x += area.x, h.viewport.y += area.y;
    } else {
        drawn.headsArea = {};  // nothing of the heads' to show
    }
    HeadsView::drawLabels(drawn.heads, pixelScale);
    drawPanel(app, t, float(area.height) / pixelScale, ImGui::GetIO().DisplaySize);
    return drawn;
}

std::size_t headCount(const AppState& app) { return std::max<std::size_t>(1, app.session.systems.size()); }

std::unique_ptr<HeadsView> openHeads(AppState& app, const HeadLook& look) {
    try {
        // llvmpipe's geometry stage is the cost: several small heads use a simplified mesh.
        const double n = double(headCount(app));
        const double detail = look.lod > 0 ? look.lod : (n <= 1 ? 1.0 : std::clamp(0.6 / n, 0.08, 0.5));
        auto view = std::make_unique<HeadsView>(look, detail);
        app.headFeatures = view->features();
        return view;
    } catch (const std::exception& e) {
        app.report(std::string("head: ") + e.what());
        return nullptr;
    }
}

}  // namespace headmotion::gui
