#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "headmotion/plot.h"
#include "headmotion/systems.h"
#include "key_events.h"
#include "panels.h"

namespace headmotion::gui {

unsigned systemColour(const SystemTrack& system) {
    if (isGroundTruthName(system.id)) return IM_COL32(230, 230, 230, 255);
    const Rgb c = seriesColour(system.id);
    return IM_COL32(c.r, c.g, c.b, 255);
}

namespace {

double linear(unsigned channel) {
    const double c = double(channel) / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double luminance(unsigned c) {
    return 0.2126 * linear(c >> IM_COL32_R_SHIFT & 0xFF) + 0.7152 * linear(c >> IM_COL32_G_SHIFT & 0xFF) + 0.0722 * linear(c >> IM_COL32_B_SHIFT & 0xFF);
}

}  // namespace

double contrastRatio(unsigned a, unsigned b) {
    const double la = luminance(a), lb = luminance(b);
    return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

unsigned readableOn(unsigned colour, unsigned background) {
    auto mix = [&](double w) {
        auto ch = [&](int shift) { return unsigned(std::lround(double(colour >> shift & 0xFF) * (1 - w) + 255.0 * w)) << shift; };
        return ch(IM_COL32_R_SHIFT) | ch(IM_COL32_G_SHIFT) | ch(IM_COL32_B_SHIFT) | (colour & IM_COL32_A_MASK);
    };
    for (int step = 0; step <= 100; ++step)
        if (contrastRatio(mix(step / 100.0), background) >= 4.5) return mix(step / 100.0);
    return IM_COL32_WHITE;
}

unsigned panelBackground() { return ImGui::GetColorU32(ImGuiCol_WindowBg); }

void handleKeys(AppState& app, KeyEvents& keys) {
    const std::vector<KeyEvent> events = keys.take();  // dropped while typing: those keys went into the text field
    if (ImGui::GetIO().WantTextInput) return;
    applyKeys(app, events);
}

void drawCameraControls(OrbitCamera& camera) {
    if (ImGui::Button("frame head")) camera.reset();
    ImGui::SameLine();
    ImGui::TextDisabled("drag: orbit, right-drag: pan, wheel: zoom; F1: help");
}

void drawHelp(AppState& app) {
    if (!app.showHelp) return;
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(display.x * 0.9f, display.y * 0.9f));
    if (ImGui::Begin("Help", &app.showHelp, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings)) {
        if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
            for (const InputHelp& h : inputHelp()) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(h.input);
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(h.action);
            }
            ImGui::EndTable();
        }
        if (ImGui::Button("Close (Esc)")) app.showHelp = false;
    }
    ImGui::End();
}

void drawControls(AppState& app) {
    Session& s = app.session;
    if (app.live) {
        ImGui::Text("live %7.2f s", app.live->shownTime());
    } else {
        if (ImGui::Button(app.clock->playing() ? "Pause" : "Play ")) app.clock->playing() ? app.clock->pause() : app.clock->play();
        ImGui::SameLine();
        ImGui::Text("%7.2f s / %.2f s", app.clock->time(), s.end);
        ImGui::SameLine();
        if (ImGui::Checkbox("loop selection (L)", &app.loop)) app.applyLoop();
    }
    // What a researcher changes most comes first, so it is in view without scrolling: alpha, the
    // systems and the split; then the camera, the head, the audio. Live, the live box replaces
    // what belongs to the experiment's takes.
    ImGui::Separator();
    drawLiveBox(app);
    ImGui::Separator();
    if (!app.live) {
        drawAlphaBox(app);
        ImGui::Separator();
    }
    for (std::size_t i = 0; i < s.systems.size(); ++i) {
        SystemTrack& sys = s.systems[i];
        ImGui::PushStyleColor(ImGuiCol_Text, readableOn(systemColour(sys), panelBackground()));
        ImGui::Checkbox((sys.label + "##" + sys.id).c_str(), &sys.visible);
        ImGui::PopStyleColor();
        if (!sys.state.empty()) {
            ImGui::SameLine();
            ImGui::TextDisabled("%s", sys.state.c_str());
        }
        if (sys.scored) {
            ImGui::SameLine();
            ImGui::TextDisabled("NMSE %.3f, local CCA (%s) %.3f [%.3f, %.3f]", sys.score.nmse, localCcaFitName(app.session.metrics.fit),
                                sys.score.localCca, sys.score.low, sys.score.high);
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("%s: NMSE %.3f, local CCA (%s) %.3f, 95 %% interval [%.3f, %.3f]", sys.label.c_str(), sys.score.nmse,
                                  localCcaFitName(app.session.metrics.fit), sys.score.localCca, sys.score.low, sys.score.high);
        }
        if (sys.fieldScored) {
            const FieldScores& f = sys.field;
            // Short, to fit the panel; the tooltip has the units and intervals.
            ImGui::TextDisabled("    BC %.2f  jerk %.0f  acc %.1f  H %.2f  L1 %.3f", f.beatConsistency.value, f.jerk.value, f.acceleration.value,
                                f.hellinger.value, f.diversity.value);
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("%s over every frame of this take (docs/metrics.md), 95 %% intervals:\nBC %.3f [%.3f, %.3f]\njerk %.0f [%.0f, %.0f] "
                                  "rad/s3\nacceleration %.2f [%.2f, %.2f] rad/s2\nHellinger (speed) %.3f [%.3f, %.3f]\nL1div %.4f [%.4f, %.4f] rad",
                                  sys.label.c_str(), f.beatConsistency.value, f.beatConsistency.low, f.beatConsistency.high, f.jerk.value, f.jerk.low,
                                  f.jerk.high, f.acceleration.value, f.acceleration.low, f.acceleration.high, f.hellinger.value, f.hellinger.low,
                                  f.hellinger.high, f.diversity.value, f.diversity.low, f.diversity.high);
        }
    }
    if (!app.live) {
        drawViewSelector(app);
        drawAlphaSweepCurve(app);
    }
    ImGui::Separator();
    drawCameraControls(app.camera);
    ImGui::SetNextItemWidth(160);
    ImGui::SliderFloat("motion gain", &app.gain, 0.0f, 3.0f, "%.2f");
    ImGui::SetNextItemWidth(160);
    ImGui::SliderFloat("smooth (s)", &app.smooth, 0.0f, 1.0f, "%.2f");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("Gaussian smoothing of every head, full width at half maximum in seconds (as predict/render --smooth).\n"
                          "The picture only: the numbers stay those of the motion as predicted.");
    for (const std::string& f : app.headFeatures) {
        // A head that cannot open its mouth or blink is worth a warning colour.
        const bool missing = f.find(": none") != std::string::npos;
        ImGui::PushStyleColor(ImGuiCol_Text, missing ? ImVec4(1.0f, 0.8f, 0.3f, 1.0f) : ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
        ImGui::TextWrapped("%s", f.c_str());
        ImGui::PopStyleColor();
    }
    if (!app.antiAliasingLine.empty()) ImGui::TextDisabled("%s", app.antiAliasingLine.c_str());
    if (!s.hasAudio()) ImGui::TextDisabled("audio: none (jaw closed)");
    else ImGui::TextWrapped("audio: %s", s.audio.path.c_str());
    if (s.hasAudio()) {
        if (app.clockNotice.silent) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.8f, 0.3f, 1.0f));
        else ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
        ImGui::TextWrapped("%s", app.clockNotice.text.c_str());
        ImGui::PopStyleColor();
    }
    if (app.live) return;
    ImGui::Separator();
    drawExperimentBox(app);
    ImGui::Separator();
    ImGui::SetNextItemWidth(220);
    const bool enter = ImGui::InputText("##folder", &app.folderBox, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if (ImGui::Button("open experiment") || enter) app.openExperiment(app.folderBox);
}

}  // namespace headmotion::gui
