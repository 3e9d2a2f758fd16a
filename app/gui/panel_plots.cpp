#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <imgui.h>

#include "panels.h"

namespace headmotion::gui {

namespace {

constexpr double kDegrees = 180.0 / M_PI;
const char* const kAxes[3] = {"rx", "ry", "rz"};

// The visible systems: what the plots show (a hidden head leaves every plot).
std::vector<const SystemTrack*> shownSystems(const Session& s, bool withTruth) {
    std::vector<const SystemTrack*> out;
    for (std::size_t i = withTruth ? 0 : 1; i < s.systems.size(); ++i)
        if (s.systems[i].visible) out.push_back(&s.systems[i]);
    return out;
}

// A legend in the top right corner of a plot: a swatch and the paper's name per system.
void legend(ImDrawList* draw, const ImVec2& origin, float width, const std::vector<const SystemTrack*>& systems) {
    float y = origin.y + 2;
    for (const SystemTrack* sys : systems) {
        const ImVec2 size = ImGui::CalcTextSize(sys->label.c_str());
        const float x = origin.x + width - size.x - 18;
        draw->AddRectFilled(ImVec2(x, y + 3), ImVec2(x + 9, y + 12), systemColour(*sys));
        draw->AddText(ImVec2(x + 13, y), IM_COL32(210, 210, 210, 255), sys->label.c_str());
        y += size.y + 1;
    }
}

// One bar chart: groups per axis, one bar per visible system, heights value(system, axis).
template <class Value>
void barGroups(const char* title, const Session& session, const char* unit, float width, Value value) {
    const std::vector<const SystemTrack*> shown = shownSystems(session, true);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(80.0f, width), std::max(60.0f, ImGui::GetContentRegionAvail().y));
    ImGui::Dummy(size);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(30, 32, 36, 255));
    char text[96];
    double top = 0;
    for (const SystemTrack* sys : shown)
        for (int a = 0; a < 3; ++a) top = std::max(top, value(*sys, a));
    std::snprintf(text, sizeof text, "%s, max %.1f %s", title, top, unit);
    draw->AddText(ImVec2(origin.x + 4, origin.y + 2), IM_COL32(220, 220, 220, 255), text);
    if (top <= 0 || shown.empty()) return;
    const float plotTop = origin.y + 18, plotBottom = origin.y + size.y - 14;
    const float groupWidth = size.x / 3.0f, barWidth = groupWidth * 0.8f / float(shown.size());
    for (int a = 0; a < 3; ++a) {
        const float gx = origin.x + groupWidth * a + groupWidth * 0.1f;
        for (std::size_t i = 0; i < shown.size(); ++i) {
            const double v = value(*shown[i], a);
            if (!std::isfinite(v)) continue;
            const float h = float(v / top) * (plotBottom - plotTop);
            draw->AddRectFilled(ImVec2(gx + barWidth * i, plotBottom - h), ImVec2(gx + barWidth * (i + 1) - 1, plotBottom), systemColour(*shown[i]));
        }
        draw->AddText(ImVec2(gx + groupWidth * 0.35f, plotBottom), IM_COL32(200, 200, 200, 255), kAxes[a]);
    }
}

}  // namespace

void drawSdPlot(const Session& s) {
    auto hasSd = [](const SystemTrack& t, int a) { return t.sd.sd.size() == 3; };
    const float half = ImGui::GetContentRegionAvail().x * 0.5f - 4;
    barGroups("SD (speaking frames)", s, "deg", half, [&](const SystemTrack& t, int a) { return hasSd(t, a) ? t.sd.sd(a) * kDegrees : 0.0; });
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
    // The per-window refit is ≥ 0; the signed definitions span -1..1.
    const double low = s.metrics.fit == LocalCcaFit::kWindow ? 0.0 : -1.0;
    char title[160];
    std::snprintf(title, sizeof title, "local CCA (%s) vs ground truth: sliding %.0f s windows every %.1f s, %.0f..1", localCcaFitName(s.metrics.fit),
                  s.metrics.window / s.metrics.frameRate, kCurveHop / s.metrics.frameRate, low);
    draw->AddText(ImVec2(origin.x + 4, origin.y + 2), IM_COL32(220, 220, 220, 255), title);
    const double span = s.end - s.start;
    if (span <= 0) return;
    const float top = origin.y + 18, bottom = origin.y + size.y - 4;
    auto at = [&](double time, double v) {
        return ImVec2(origin.x + float((time - s.start) / span) * size.x, bottom - float((std::clamp(v, low, 1.0) - low) / (1.0 - low)) * (bottom - top));
    };
    const std::vector<const SystemTrack*> shown = shownSystems(s, false);
    for (const SystemTrack* sys : shown) {
        for (std::size_t k = 0; k + 1 < sys->ccaScores.size(); ++k)
            draw->AddLine(at(sys->ccaTimes[k], sys->ccaScores[k]), at(sys->ccaTimes[k + 1], sys->ccaScores[k + 1]), systemColour(*sys), 1.5f);
        if (sys->ccaScores.size() == 1) draw->AddCircleFilled(at(sys->ccaTimes[0], sys->ccaScores[0]), 3.0f, systemColour(*sys));
    }
    legend(draw, ImVec2(origin.x, origin.y + 16), size.x, shown);
    const float x = at(t, 0).x;
    draw->AddLine(ImVec2(x, top), ImVec2(x, bottom), IM_COL32(255, 80, 60, 255), 2.0f);
}

}  // namespace headmotion::gui
