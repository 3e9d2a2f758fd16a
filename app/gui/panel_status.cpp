// The status line: a strip along the bottom of the window that never scrolls away, so an
// error, a warning, a run's progress and time left and the retrain state are always in view.
#include <cstdio>

#include <imgui.h>

#include "panels.h"
#include "plot_layout.h"

namespace headmotion::gui {

namespace {

std::string timeLeft(double seconds) {
    if (seconds < 0) return "estimating the time left";
    char text[48];
    const long s = long(seconds + 0.5);
    if (s >= 60) std::snprintf(text, sizeof text, "%ldm%02lds left", s / 60, s % 60);
    else std::snprintf(text, sizeof text, "%lds left", s);
    return text;
}

}  // namespace

float statusLineHeight() { return ImGui::GetFrameHeightWithSpacing() * 2.0f + ImGui::GetStyle().WindowPadding.y * 2.0f; }

void drawStatusLine(AppState& app) {
    // Line 1: what is running (the experiment, else a retrain), or "ready".
    const ExperimentStatus st = app.experiment.status();
    if (st.running) {
        ImGui::SetNextItemWidth(180);
        ImGui::ProgressBar(float(st.fraction), ImVec2(180, 0));
        ImGui::SameLine();
        if (ImGui::SmallButton("Cancel")) app.experiment.cancel();
        ImGui::SameLine();
        ImGui::Text("experiment into %s: %s, %s", app.runningInto.c_str(), st.stage.c_str(), timeLeft(st.secondsLeft).c_str());
    } else if (app.alphaSweep && app.alphaSweep->busy()) {
        ImGui::Text("alpha: %s", app.alphaSweep->status().c_str());
    } else {
        ImGui::TextDisabled("ready%s", app.session.folder.empty() ? "" : (": " + app.session.folder).c_str());
    }
    // Line 2: the newest error (red), else the newest warning (yellow), with a count and a clear.
    const bool error = !app.errors.empty();
    const std::vector<std::string>& list = error ? app.errors : app.warnings;
    if (list.empty()) {
        ImGui::TextDisabled("%s", app.notice.empty() ? "no messages" : app.notice.c_str());
        return;
    }
    if (list.size() > 1) {
        ImGui::TextDisabled("(%zu)", list.size());
        if (ImGui::IsItemHovered()) {
            ImGui::BeginTooltip();
            for (const std::string& m : list) ImGui::TextUnformatted(m.c_str());
            ImGui::EndTooltip();
        }
        ImGui::SameLine();
    }
    if (ImGui::SmallButton("clear")) {
        app.errors.clear();
        if (!error) app.warnings.clear();
        return;
    }
    ImGui::SameLine();
    // One line always: cut to the window, the whole message in a tooltip.
    const std::string shown = fitText(list.back(), ImGui::GetContentRegionAvail().x);
    ImGui::TextColored(error ? ImVec4(1.0f, 0.45f, 0.4f, 1.0f) : ImVec4(1.0f, 0.8f, 0.3f, 1.0f), "%s", shown.c_str());
    if (shown != list.back() && ImGui::IsItemHovered()) {
        ImGui::BeginTooltip();
        ImGui::PushTextWrapPos(ImGui::GetIO().DisplaySize.x * 0.8f);
        ImGui::TextUnformatted(list.back().c_str());
        ImGui::PopTextWrapPos();
        ImGui::EndTooltip();
    }
}

}  // namespace headmotion::gui
