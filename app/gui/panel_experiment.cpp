#include <algorithm>
#include <cstdio>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "panels.h"

namespace headmotion::gui {

namespace {

std::string clockText(double seconds) {
    if (seconds < 0) return "estimating";
    char text[32];
    const long s = long(seconds + 0.5);
    if (s >= 60) std::snprintf(text, sizeof text, "%ldm%02lds left", s / 60, s % 60);
    else std::snprintf(text, sizeof text, "%lds left", s);
    return text;
}

}  // namespace

void drawExperimentBox(AppState& app) {
    const ExperimentStatus st = app.experiment.status();
    ImGui::TextDisabled("take (or drop a .wav and a .bvh on the window)");
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("audio##take", &app.take.audio);
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("motion##take", &app.take.motion);
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("out##take", &app.take.outDir);
    if (st.running) {
        ImGui::ProgressBar(float(st.fraction), ImVec2(-70, 0));
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) app.experiment.cancel();
        ImGui::TextWrapped("%s", st.stage.c_str());
        ImGui::TextDisabled("%s", clockText(st.secondsLeft).c_str());
    } else {
        if (ImGui::Button("run experiment")) app.runExperiment();
        ImGui::SameLine();
        ImGui::Checkbox("quick", &app.take.quick);
    }
}

void drawAlphaBox(AppState& app) {
    if (!app.retrain) {
        ImGui::TextDisabled("alpha: open an experiment with models/ to retrain");
        return;
    }
    const bool usable = app.retrain->ready();
    if (!usable) ImGui::BeginDisabled();
    ImGui::SetNextItemWidth(160);
    ImGui::SliderFloat("alpha", &app.alpha.alpha, 0.0f, 4.0f, "%.2f");
    const bool released = ImGui::IsItemDeactivatedAfterEdit();
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80);
    ImGui::InputInt("epochs", &app.alpha.epochs);
    app.alpha.epochs = std::clamp(app.alpha.epochs, 1, 200);
    const bool epochsDone = ImGui::IsItemDeactivatedAfterEdit();
    if (!usable) ImGui::EndDisabled();
    // Retrain when the slider is let go (not on every pixel of a drag).
    if (usable && (released || epochsDone)) app.requestAlpha();
    const std::string status = app.retrain->status();
    if (app.retrain->failed()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", status.c_str());
    else ImGui::TextDisabled("%s%s", app.retrain->busy() ? "retraining in the background: " : "", status.c_str());
}

}  // namespace headmotion::gui
