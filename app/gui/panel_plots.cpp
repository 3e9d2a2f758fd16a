#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <imgui.h>

#include "panels.h"
#include "plot_layout.h"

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

constexpr unsigned kPlotBackground = IM_COL32(30, 32, 36, 255), kTitleColour = IM_COL32(220, 220, 220, 255),
                   kTickColour = IM_COL32(170, 170, 170, 255), kGridColour = IM_COL32(60, 62, 68, 255);

// The legend's width: the widest paper name plus its swatch.
float legendWidth(const std::vector<const SystemTrack*>& systems) {
    float w = 0;
    for (const SystemTrack* sys : systems) w = std::max(w, textWidth(sys->label) + 14);
    return w;
}

// A legend in its own column beside the curves: a swatch and the paper's name per system (cut
// to the column when the plot is narrow, the whole name in a tooltip).
void legend(ImDrawList* draw, const Rect& column, const std::vector<const SystemTrack*>& systems) {
    float y = column.y;
    const float line = ImGui::GetTextLineHeight() + 1;
    for (const SystemTrack* sys : systems) {
        if (y + line > column.bottom() + 1) break;
        draw->AddRectFilled(ImVec2(column.x, y + 3), ImVec2(column.x + 9, y + 12), systemColour(*sys));
        const std::string name = fitText(sys->label, column.w - 13);
        draw->AddText(ImVec2(column.x + 13, y), kTitleColour, name.c_str());
        if (name != sys->label && ImGui::IsMouseHoveringRect(ImVec2(column.x, y), ImVec2(column.right(), y + line))) ImGui::SetTooltip("%s", sys->label.c_str());
        y += line;
    }
}

// A plot's frame: background, the title cut to its line (whole in a tooltip), and the layout.
PlotLayout plotFrame(const std::string& title, float width, float height, bool xTicks, float legend) {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(80.0f, width), std::max(60.0f, height));
    ImGui::Dummy(size);
    const bool hovered = ImGui::IsItemHovered();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), kPlotBackground);
    const PlotLayout p = plotLayout({origin.x, origin.y, size.x, size.y}, ImGui::GetTextLineHeight(), textWidth("-0.5"), xTicks, legend);
    const std::string shown = fitText(title, p.title.w);
    draw->AddText(ImVec2(p.title.x, p.title.y), kTitleColour, shown.c_str());
    if (hovered && shown != title && ImGui::IsMouseHoveringRect(ImVec2(p.title.x, p.title.y), ImVec2(p.title.right(), p.title.bottom())))
        ImGui::SetTooltip("%s", title.c_str());
    return p;
}

// Tick labels and grid lines for values ticks on [lo, hi] along the y axis of `p`.
void yTicks(ImDrawList* draw, const PlotLayout& p, double lo, double hi, const std::vector<double>& ticks, const char* format) {
    for (double v : ticks) {
        const float y = p.area.bottom() - float((v - lo) / (hi - lo)) * p.area.h;
        draw->AddLine(ImVec2(p.area.x, y), ImVec2(p.area.right(), y), kGridColour);
        char text[32];
        std::snprintf(text, sizeof text, format, v);
        const float h = ImGui::GetTextLineHeight();
        draw->AddText(ImVec2(p.yTicks.right() - textWidth(text), std::clamp(y - h * 0.5f, p.yTicks.y - h * 0.5f, p.yTicks.bottom() - h * 0.5f)), kTickColour,
                      text);
    }
}

// One bar chart: groups per axis, one bar per visible system, heights value(system, axis), with
// ticks in `unit`.
template <class Value>
void barGroups(const char* title, const Session& session, const char* unit, float width, Value value) {
    const std::vector<const SystemTrack*> shown = shownSystems(session, true);
    double top = 0;
    for (const SystemTrack* sys : shown)
        for (int a = 0; a < 3; ++a) top = std::max(top, value(*sys, a));
    const std::vector<double> ticks = niceTicks(0, top, 4);
    const double hi = ticks.empty() ? top : std::max(top, ticks.back());
    const PlotLayout p = plotFrame(std::string(title) + " (" + unit + ")", width, ImGui::GetContentRegionAvail().y, true, 0);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    if (top <= 0 || shown.empty()) return;
    yTicks(draw, p, 0, hi, ticks, "%g");
    const float groupWidth = p.area.w / 3.0f, barWidth = groupWidth * 0.8f / float(shown.size());
    for (int a = 0; a < 3; ++a) {
        const float gx = p.area.x + groupWidth * a + groupWidth * 0.1f;
        for (std::size_t i = 0; i < shown.size(); ++i) {
            const double v = value(*shown[i], a);
            if (!std::isfinite(v)) continue;
            const float h = float(v / hi) * p.area.h;
            draw->AddRectFilled(ImVec2(gx + barWidth * i, p.area.bottom() - h), ImVec2(gx + barWidth * (i + 1) - 1, p.area.bottom()),
                                systemColour(*shown[i]));
        }
        draw->AddText(ImVec2(gx + groupWidth * 0.35f, p.xTicks.y), kTickColour, kAxes[a]);
    }
}

}  // namespace

void drawSdPlot(const Session& s) {
    auto hasSd = [](const SystemTrack& t, int a) { return t.sd.sd.size() == 3; };
    const float half = ImGui::GetContentRegionAvail().x * 0.5f - 4;
    barGroups("SD, speaking frames", s, "deg", half, [&](const SystemTrack& t, int a) { return hasSd(t, a) ? t.sd.sd(a) * kDegrees : 0.0; });
    ImGui::SameLine();
    barGroups("SD of velocity", s, "deg/s", ImGui::GetContentRegionAvail().x, [&](const SystemTrack& t, int a) {
        return t.sd.sdVelocity.size() == 3 ? t.sd.sdVelocity(a) * kDegrees : 0.0;
    });
}

void drawCcaPlot(const Session& s, double t) {
    const std::vector<const SystemTrack*> shown = shownSystems(s, false);
    // The per-window refit is >= 0; the signed definitions span -1..1.
    const double low = s.metrics.fit == LocalCcaFit::kWindow ? 0.0 : -1.0;
    char title[160];
    std::snprintf(title, sizeof title, "local CCA (%s) vs ground truth, sliding %.0f s windows every %.1f s", localCcaFitName(s.metrics.fit),
                  s.metrics.window / s.metrics.frameRate, kCurveHop / s.metrics.frameRate);
    const PlotLayout p = plotFrame(title, ImGui::GetContentRegionAvail().x, ImGui::GetContentRegionAvail().y, true, legendWidth(shown));
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const double span = s.end - s.start;
    if (span <= 0) return;
    yTicks(draw, p, low, 1.0, low < 0 ? std::vector<double>{-1, -0.5, 0, 0.5, 1} : std::vector<double>{0, 0.5, 1}, "%.1f");
    for (double v : niceTicks(s.start, s.end, std::max(2, int(p.area.w / 70)))) {
        const float x = p.area.x + float((v - s.start) / span) * p.area.w;
        char text[32];
        std::snprintf(text, sizeof text, "%g s", v);
        draw->AddLine(ImVec2(x, p.area.bottom()), ImVec2(x, p.area.bottom() + 3), kTickColour);
        draw->AddText(ImVec2(std::min(x + 2, p.xTicks.right() - textWidth(text)), p.xTicks.y), kTickColour, text);
    }
    auto at = [&](double time, double v) {
        return ImVec2(p.area.x + float((time - s.start) / span) * p.area.w, p.area.bottom() - float((std::clamp(v, low, 1.0) - low) / (1.0 - low)) * p.area.h);
    };
    draw->PushClipRect(ImVec2(p.area.x, p.area.y), ImVec2(p.area.right(), p.area.bottom()), true);
    for (const SystemTrack* sys : shown) {
        for (std::size_t k = 0; k + 1 < sys->ccaScores.size(); ++k)
            draw->AddLine(at(sys->ccaTimes[k], sys->ccaScores[k]), at(sys->ccaTimes[k + 1], sys->ccaScores[k + 1]), systemColour(*sys), 1.5f);
        if (sys->ccaScores.size() == 1) draw->AddCircleFilled(at(sys->ccaTimes[0], sys->ccaScores[0]), 3.0f, systemColour(*sys));
    }
    const float x = at(t, 0).x;
    draw->AddLine(ImVec2(x, p.area.y), ImVec2(x, p.area.bottom()), IM_COL32(255, 80, 60, 255), 2.0f);
    draw->PopClipRect();
    legend(draw, p.legend, shown);
}

}  // namespace headmotion::gui
