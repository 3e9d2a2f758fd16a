#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "panels.h"

namespace headmotion::gui {

namespace {

constexpr double kDegrees = 180.0 / M_PI;
const char* const kAxes[3] = {"rx", "ry", "rz"};

// One bar chart: groups per axis, one bar per system, heights value(system, axis).
template <class Value>
void barGroups(const char* title, const Session& s, const char* unit, float width, Value value) {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(80.0f, width), std::max(60.0f, ImGui::GetContentRegionAvail().y));
    ImGui::Dummy(size);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(30, 32, 36, 255));
    char text[96];
    double top = 0;
    for (std::size_t i = 0; i < s.systems.size(); ++i)
        for (int a = 0; a < 3; ++a) top = std::max(top, value(s.systems[i], a));
    std::snprintf(text, sizeof text, "%s, max %.1f %s", title, top, unit);
    draw->AddText(ImVec2(origin.x + 4, origin.y + 2), IM_COL32(220, 220, 220, 255), text);
    if (top <= 0 || s.systems.empty()) return;
    const float plotTop = origin.y + 18, plotBottom = origin.y + size.y - 14;
    const float groupWidth = size.x / 3.0f, barWidth = groupWidth * 0.8f / float(s.systems.size());
    for (int a = 0; a < 3; ++a) {
        const float gx = origin.x + groupWidth * a + groupWidth * 0.1f;
        for (std::size_t i = 0; i < s.systems.size(); ++i) {
            const double v = value(s.systems[i], a);
            if (!std::isfinite(v)) continue;
            const float h = float(v / top) * (plotBottom - plotTop);
            draw->AddRectFilled(ImVec2(gx + barWidth * i, plotBottom - h), ImVec2(gx + barWidth * (i + 1) - 1, plotBottom), systemColour(i));
        }
        draw->AddText(ImVec2(gx + groupWidth * 0.35f, plotBottom), IM_COL32(200, 200, 200, 255), kAxes[a]);
    }
}

}  // namespace

void drawSdPlot(const Session& s) {
    auto hasSd = [](const SystemTrack& t, int a) { return t.sd.sd.size() == 3; };
    const float half = ImGui::GetContentRegionAvail().x * 0.5f - 4;
    barGroups("SD", s, "deg", half, [&](const SystemTrack& t, int a) { return hasSd(t, a) ? t.sd.sd(a) * kDegrees : 0.0; });
    ImGui::SameLine();
    barGroups("SD velocity", s, "deg/s", ImGui::GetContentRegionAvail().x, [&](const SystemTrack& t, int a) {
        return t.sd.sdVelocity.size() == 3 ? t.sd.sdVelocity(a) * kDegrees : 0.0;
    });
}

void drawCcaPlot(const Session& s, double t) {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(80.0f, ImGui::GetContentRegionAvail().x), std::max(60.0f, ImGui::GetContentRegionAvail().y));
    ImGui::Dummy(size);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(30, 32, 36, 255));
    draw->AddText(ImVec2(origin.x + 4, origin.y + 2), IM_COL32(220, 220, 220, 255), "local CCA vs ground truth (3 s windows), 0..1");
    const double span = s.end - s.start;
    if (span <= 0) return;
    const float top = origin.y + 18, bottom = origin.y + size.y - 4;
    auto at = [&](double time, double v) {
        return ImVec2(origin.x + float((time - s.start) / span) * size.x, bottom - float(std::clamp(v, 0.0, 1.0)) * (bottom - top));
    };
    for (std::size_t i = 1; i < s.systems.size(); ++i) {
        const SystemTrack& sys = s.systems[i];
        if (!sys.visible) continue;
        for (std::size_t k = 0; k + 1 < sys.ccaScores.size(); ++k)
            draw->AddLine(at(sys.ccaTimes[k], sys.ccaScores[k]), at(sys.ccaTimes[k + 1], sys.ccaScores[k + 1]), systemColour(i), 1.5f);
        if (sys.ccaScores.size() == 1) draw->AddCircleFilled(at(sys.ccaTimes[0], sys.ccaScores[0]), 3.0f, systemColour(i));
    }
    const float x = at(t, 0).x;
    draw->AddLine(ImVec2(x, top), ImVec2(x, bottom), IM_COL32(255, 80, 60, 255), 2.0f);
}

}  // namespace headmotion::gui
