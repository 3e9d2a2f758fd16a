#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "panels.h"

namespace headmotion::gui {

namespace fs = std::filesystem;

namespace {

// A cross-validation (experiment.h): the pooled folder lists its folds, each a complete experiment in
// folds/fold<k> that the viewer opens (its test stretch, its own models and alpha sweep); a
// fold's folder offers the way back to the pooled one.
void drawFoldSelector(AppState& app) {
    const Session& s = app.session;
    const std::vector<int> folds = s.experiment->foldsIn(kTest);
    const std::string pooled = pooledFolderOf(s.folder);
    if (folds.empty() && pooled.empty()) return;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(130);
    const std::string current = pooled.empty() ? "all folds" : fs::path(s.folder).lexically_normal().filename().string() + " only";
    if (ImGui::BeginCombo("##fold", current.c_str())) {
        if (!pooled.empty()) {
            if (ImGui::Selectable("all folds (pooled)")) app.openExperiment(pooled);
        } else {
            for (int k : folds)
                if (ImGui::Selectable(("fold " + std::to_string(k) + " (its own experiment)").c_str())) app.openExperiment(foldFolder(s.folder, k));
        }
        ImGui::EndCombo();
    }
}

}  // namespace

void drawViewSelector(AppState& app) {
    const Session& s = app.session;
    if (!s.experiment) return;
    int split = s.split, take = s.take;
    ImGui::TextDisabled("show");
    for (int k = 0; k < kSplitCount; ++k) {
        if (!s.experiment->hasSplit(k)) continue;
        ImGui::SameLine();
        if (ImGui::RadioButton(splitName(k), split == k)) split = k, take = -1;
    }
    if (s.takes.size() > 1) {
        ImGui::SameLine();
        ImGui::SetNextItemWidth(std::max(110.0f, ImGui::GetContentRegionAvail().x));
        const std::string current = s.takeName(s.take) + (s.pooled ? " (numbers: all takes)" : "");
        if (ImGui::BeginCombo("##take", current.c_str())) {
            for (int k : s.takes)
                if (ImGui::Selectable(s.takeName(k).c_str(), k == s.take && !s.pooled)) {
                    take = k;
                    app.session.pooled = false;
                    if (k == s.take) computeMetrics(app.session);
                }
            // The split's pooled row of table2.csv; the heads go on playing the shown take.
            if (ImGui::Selectable(("all " + std::to_string(s.takes.size()) + " takes (pooled numbers)").c_str(), s.pooled)) {
                app.session.pooled = true;
                computeMetrics(app.session);
            }
            ImGui::EndCombo();
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", current.c_str());
    } else {
        ImGui::SameLine();
        ImGui::TextDisabled("%s", s.takeName(s.take).c_str());
    }
    if (split != s.split || take != s.take) app.showSplit(split, take);
    drawFoldSelector(app);
}

void drawExperimentBox(AppState& app) {
    const ExperimentStatus st = app.experiment.status();
    ImGui::TextDisabled("take (or drop a .wav and a .bvh on the window)");
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("audio##take", &app.take.audio);
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("motion##take", &app.take.motion);
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("out##take", &app.take.outDir);
    // Where the run will write, said before it starts: an existing folder is kept unless the
    // user ticks "replace".
    if (!st.running && !app.take.outDir.empty() && fs::exists(app.take.outDir)) {
        ImGui::Checkbox("replace it", &app.take.replace);
        ImGui::SameLine();
        if (app.take.replace) ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.3f, 1.0f), "the run replaces %s", app.take.outDir.c_str());
        else ImGui::TextDisabled("exists: the run writes %s", app.take.target().c_str());
    }
    if (st.running) {
        ImGui::TextDisabled("running: progress and Cancel on the status line below");
    } else {
        if (ImGui::Button("run experiment")) app.runExperiment();
        ImGui::SameLine();
        ImGui::Checkbox("quick", &app.take.quick);
    }
}

namespace {

// Local CCA of M_CCCAE (and + post-filter) against alpha for every alpha trained so far, with
// their 95 % intervals as whiskers: the sweep so far, on the shown split and take.
void drawAlphaCurve(const std::vector<AlphaPoint>& points, const Session& s) {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(120.0f, ImGui::GetContentRegionAvail().x), 90.0f);
    ImGui::Dummy(size);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(30, 32, 36, 255));
    // The sweep scores under the window's fit (--local-cca-fit, else the experiment's), as the panel.
    char title[96];
    std::snprintf(title, sizeof title, "local CCA (%s) [95 %% CI] against alpha", localCcaFitName(s.metrics.fit));
    draw->AddText(ImVec2(origin.x + 4, origin.y + 2), IM_COL32(220, 220, 220, 255), title);
    if (points.empty()) return;
    double lo = 1, hi = 0, aMax = 0;
    for (const AlphaPoint& p : points) {
        aMax = std::max(aMax, p.alpha);
        for (const auto* r : {&p.cccae, &p.cccaePf})
            if (*r && std::isfinite((*r)->low) && std::isfinite((*r)->high)) lo = std::min(lo, (*r)->low), hi = std::max(hi, (*r)->high);
    }
    if (!(hi > lo)) lo = 0, hi = 1;
    aMax = std::max(aMax, 1.0);
    const float left = origin.x + 30, right = origin.x + size.x - 8, top = origin.y + 18, bottom = origin.y + size.y - 14;
    auto at = [&](double a, double v) { return ImVec2(left + float(a / aMax) * (right - left), bottom - float((v - lo) / (hi - lo)) * (bottom - top)); };
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", hi);
    draw->AddText(ImVec2(origin.x + 2, top - 6), IM_COL32(170, 170, 170, 255), text);
    std::snprintf(text, sizeof text, "%.2f", lo);
    draw->AddText(ImVec2(origin.x + 2, bottom - 8), IM_COL32(170, 170, 170, 255), text);
    std::snprintf(text, sizeof text, "alpha 0 .. %.2g", aMax);
    draw->AddText(ImVec2(right - 80, bottom), IM_COL32(170, 170, 170, 255), text);
    for (const auto& [member, id] : {std::pair{&AlphaPoint::cccae, "cccae"}, {&AlphaPoint::cccaePf, "cccae_pf"}}) {
        SystemTrack look;
        look.id = id;
        const unsigned colour = systemColour(look);
        ImVec2 previous(-1, -1);
        for (const AlphaPoint& p : points) {
            const auto& r = p.*member;
            if (!r || !std::isfinite(r->localCca)) continue;
            const ImVec2 c = at(p.alpha, r->localCca);
            draw->AddLine(at(p.alpha, r->low), at(p.alpha, r->high), colour, 1.0f);
            draw->AddCircleFilled(c, 3.0f, colour);
            if (previous.x >= 0) draw->AddLine(previous, c, colour, 1.5f);
            previous = c;
        }
    }
    (void)s;
}

}  // namespace

void drawAlphaBox(AppState& app) {
    if (!app.alphaSweep) {
        // A headless picture (screenshot) opens no retraining worker, though the folder may have models.
        if (!app.session.folder.empty() && fs::is_directory(fs::path(app.session.folder) / "models"))
            ImGui::TextWrapped("alpha %s: retrain it in the window (headmotion-gui --experiment)", alphaText(app.alpha.alpha).c_str());
        else
            ImGui::TextDisabled("alpha: open an experiment with models/ to retrain");
        return;
    }
    const bool usable = app.alphaSweep->ready();
    if (!usable) ImGui::BeginDisabled();
    // The slider snaps to the usual values; the box beside it takes any other.
    constexpr int stops = int(sizeof kAlphaStops / sizeof kAlphaStops[0]);
    int stop = 0;
    for (int k = 1; k < stops; ++k)
        if (std::abs(kAlphaStops[k] - app.alpha.alpha) < std::abs(kAlphaStops[stop] - app.alpha.alpha)) stop = k;
    const bool onStop = std::abs(kAlphaStops[stop] - app.alpha.alpha) < 1e-6f;
    ImGui::SetNextItemWidth(140);
    const std::string shown = onStop ? alphaText(kAlphaStops[stop]) : "(" + alphaText(app.alpha.alpha) + ")";
    bool released = false;
    if (ImGui::SliderInt("alpha##stops", &stop, 0, stops - 1, shown.c_str(), ImGuiSliderFlags_NoInput)) app.alpha.alpha = kAlphaStops[stop];
    released |= ImGui::IsItemDeactivatedAfterEdit();
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    float typed = app.alpha.alpha;
    if (ImGui::InputFloat("##alphaTyped", &typed, 0.0f, 0.0f, "%.3g", ImGuiInputTextFlags_EnterReturnsTrue) && typed >= 0.0f && typed <= 100.0f) {
        app.alpha.alpha = typed;
        released = true;
    }
    if (!usable) ImGui::EndDisabled();
    // Retrain when the slider is let go (not on every pixel of a drag) or a typed value is entered.
    if (usable && released) app.requestAlpha();
    const AlphaSweepJobProgress p = app.alphaSweep->progress();
    if (p.active) {
        ImGui::SameLine();
        if (ImGui::SmallButton("cancel##alpha")) app.cancelAlpha();
        ImGui::ProgressBar(float(p.fraction), ImVec2(-1, 0));
    }
    const std::string status = app.alphaSweep->status();
    if (app.alphaSweep->failed()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", status.c_str());
    else ImGui::TextDisabled("%s", status.c_str());
    if (usable && ImGui::IsItemHovered())
        ImGui::SetTooltip("each alpha: from %s, %s", app.alphaSweep->startsFrom().c_str(), app.alphaSweep->budget().describe().c_str());
}

void drawAlphaSweepCurve(AppState& app) {
    if (app.alphaSweep && app.alphaSweep->ready()) drawAlphaCurve(app.alphaSweep->points(), app.session);
}

}  // namespace headmotion::gui
