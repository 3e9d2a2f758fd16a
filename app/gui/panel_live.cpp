// The live box: the "microphone" toggle, what the live path runs at (frames/s, latency, the
// head's lag behind the voice, overruns and underruns), its settings and the take's saving.
#include <cstdio>
#include <filesystem>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "panels.h"

namespace headmotion::gui {

namespace {

const ImVec4 kWarning(1.0f, 0.8f, 0.3f, 1.0f);

}  // namespace

void drawLiveBox(AppState& app) {
    LiveControl& c = app.liveControl;
    const std::string toggle = c.from.empty() ? "microphone" : "live from " + std::filesystem::path(c.from).filename().string();
    bool on = app.live != nullptr;
    if (ImGui::Checkbox(toggle.c_str(), &on)) on ? app.startLive() : app.stopLive();
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("The experiment's models drive the heads from %s as it comes (docs/viewer.md, Live mode).",
                          c.from.empty() ? "the microphone" : "the file, in real time");
    if (app.live) {
        const LiveStats st = app.live->stats();
        ImGui::SameLine();
        ImGui::TextDisabled("%s", app.live->source().device().c_str());
        ImGui::Text("%.0f frames/s   latency %.0f ms (p50 %.0f, p95 %.0f, p99 %.0f)", st.framesPerSecond, st.latency * 1e3, st.p50 * 1e3,
                    st.p95 * 1e3, st.p99 * 1e3);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Latency: from the capture time of the newest sample the frame on screen depends on to the moment it\n"
                              "is on screen. The head follows the voice later by the stream's look-ahead too (%.0f ms).",
                              st.lookaheadSeconds * 1e3);
        ImGui::SameLine();
        ImGui::TextDisabled("head %.0f ms behind the voice", st.lag * 1e3);
        const bool lost = st.overruns > 0 || st.underruns > 0;
        if (lost) ImGui::PushStyleColor(ImGuiCol_Text, kWarning);
        ImGui::Text("overruns %lld   underruns %lld", st.overruns, st.underruns);
        if (lost) ImGui::PopStyleColor();
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Overruns: samples lost (the buffer was full, or the device overflowed).\n"
                              "Underruns: the device ran dry, or the file's blocks came late.");
        if (app.live->ended()) {
            ImGui::SameLine();
            ImGui::TextDisabled("(the file has played)");
        }
    }
    // Settings: a change restarts a running live session with them (a new take, saved over the
    // last one when recording).
    bool restart = ImGui::Checkbox("post-filtered heads", &c.postfilter);
    ImGui::SetNextItemWidth(120);  // its own line: the panel is narrow
    ImGui::SliderInt("look-ahead (frames)", &c.lookahead, 0, 25);
    restart |= ImGui::IsItemDeactivatedAfterEdit();  // once the slider is let go, not at every step of the drag
    if (c.lookahead < 25) {
        ImGui::SameLine();
        ImGui::TextColored(kWarning, "not the paper's model");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("The regression was trained with 25 future frames; fewer are padded with the last one.\n"
                              "Its local CCA offline per look-ahead: bench/RESULTS.md.");
    }
    if (restart && app.live) {
        app.stopLive();
        app.startLive();
    }
    ImGui::SetNextItemWidth(220);
    ImGui::InputTextWithHint("##record", "take folder", &c.record);
    ImGui::SameLine();
    ImGui::BeginDisabled(!app.live || c.record.empty());
    if (ImGui::Button("save take")) app.saveLive(c.record);
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("audio.wav, <system>.csv (as `headmotion predict` writes them) and frames.csv; also when live stops");
    if (!c.problem.empty()) ImGui::TextColored(kWarning, "%s", c.problem.c_str());
}

}  // namespace headmotion::gui
