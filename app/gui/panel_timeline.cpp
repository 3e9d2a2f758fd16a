#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "panels.h"

namespace headmotion::gui {

void drawTimeline(AppState& app, double t) {
    const Session& s = app.session;
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(50.0f, ImGui::GetContentRegionAvail().x), 56.0f);
    ImGui::InvisibleButton("timeline", size);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(30, 32, 36, 255));
    const double span = s.end - s.start;
    if (span <= 0) return;
    auto xAt = [&](double time) { return origin.x + float((time - s.start) / span) * size.x; };

    // Speaking mask: a green band along the bottom for every run of speaking frames.
    const auto& times = s.systems.empty() ? std::vector<double>{} : s.systems.front().clip.motion.time;
    for (std::size_t i = 0; i < s.speaking.size() && i < times.size();) {
        if (!s.speaking[i]) { ++i; continue; }
        std::size_t j = i;
        while (j < s.speaking.size() && j < times.size() && s.speaking[j]) ++j;
        const double endTime = j < times.size() ? times[j] : s.end;
        draw->AddRectFilled(ImVec2(xAt(times[i]), origin.y + size.y - 8), ImVec2(xAt(endTime), origin.y + size.y),
                            IM_COL32(60, 170, 90, 255));
        i = j;
    }
    // Waveform: min/max of the analysis signal in each pixel column.
    if (s.hasAudio()) {
        const Signal& a = s.audio.analysis;
        const float mid = origin.y + (size.y - 8) * 0.5f, half = (size.y - 10) * 0.5f;
        for (int px = 0; px < int(size.x); ++px) {
            const double t0 = s.start + span * px / size.x, t1 = s.start + span * (px + 1) / size.x;
            const long i0 = std::clamp(long(t0 * a.rate), 0L, long(a.samples.size())), i1 = std::clamp(long(t1 * a.rate), i0, long(a.samples.size()));
            if (i1 <= i0) continue;
            const auto [lo, hi] = std::minmax_element(a.samples.begin() + i0, a.samples.begin() + i1);
            draw->AddLine(ImVec2(origin.x + px, mid - *hi * half), ImVec2(origin.x + px, mid - *lo * half + 1), IM_COL32(120, 140, 170, 255));
        }
    }
    // The loop selection: a band, brighter while looping.
    if (app.loopTo > app.loopFrom)
        draw->AddRectFilled(ImVec2(xAt(app.loopFrom), origin.y), ImVec2(xAt(app.loopTo), origin.y + size.y),
                            app.loop ? IM_COL32(240, 200, 80, 70) : IM_COL32(200, 200, 200, 40));
    // Time ticks: the largest of 1, 2, 5, 10, 20, 30, 60 s that keeps labels ~80 px apart.
    {
        double step = 60;
        for (double c : {1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0})
            if (size.x * c / span >= 80) {
                step = c;
                break;
            }
        for (double tick = std::ceil(s.start / step) * step; tick <= s.end; tick += step) {
            const float px = xAt(tick);
            draw->AddLine(ImVec2(px, origin.y), ImVec2(px, origin.y + 5), IM_COL32(200, 200, 200, 160));
            char label[24];
            std::snprintf(label, sizeof label, "%.0f s", tick);
            draw->AddText(ImVec2(px + 2, origin.y), IM_COL32(190, 190, 190, 200), label);
        }
    }
    // Playhead.
    const float x = xAt(t);
    draw->AddLine(ImVec2(x, origin.y), ImVec2(x, origin.y + size.y), IM_COL32(255, 80, 60, 255), 2.0f);

    // A click seeks; a drag selects the range to loop (the loop follows a new selection).
    auto timeAt = [&](float px) { return s.start + std::clamp(double(px - origin.x) / size.x, 0.0, 1.0) * span; };
    if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 4.0f)) {
        const double a = timeAt(ImGui::GetIO().MouseClickedPos[0].x), b = timeAt(ImGui::GetIO().MousePos.x);
        app.loopFrom = std::min(a, b);
        app.loopTo = std::max(a, b);
        app.selecting = true;
    } else if (ImGui::IsItemDeactivated()) {
        if (app.selecting) {
            app.selecting = false;
            if (app.loop) app.applyLoop();
        } else {
            app.clock->seek(timeAt(ImGui::GetIO().MousePos.x));
        }
    }
}

}  // namespace headmotion::gui
