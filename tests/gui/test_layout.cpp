// The window's layout at the sizes a newcomer meets (1600x900, 1000x700), from the UI's own
// layout code with ImGui's font: the heads' labels stay inside their cells and never overlap,
// a plot's legend sits beside its curves, and label colours read on the dark background.
#include <gtest/gtest.h>

#include <imgui.h>

#include "app_state.h"
#include "compose.h"
#include "headmotion/systems.h"
#include "heads_view.h"
#include "imgui_frames.h"
#include "panels.h"
#include "plot_layout.h"

using namespace headmotion;
using namespace headmotion::gui;

namespace {

// A context and an open frame: CalcTextSize needs the frame's font.
struct ImGuiFont {
    ImGuiFont() { ImGui::NewFrame(); }
    ~ImGuiFont() { ImGui::EndFrame(); }
    headmotion::gui::test::ImGuiFrames frames;  // constructed first
};

// Seven heads (the ground truth and six systems), as drawFrame lays them out over 58 % of the window.
std::vector<LabelledViewport> sevenHeads(int width, int height) {
    const std::vector<render::Viewport> cells = render::gridLayout(7, width, int(float(height) * AppState::Layout{}.headsShare));
    std::vector<LabelledViewport> heads;
    std::vector<std::string> ids{"groundtruth"};
    for (const SystemInfo& s : systemRegistry()) ids.push_back(s.id);
    for (std::size_t i = 0; i < 7; ++i) {
        LabelledViewport h;
        h.id = ids[i];
        h.name = systemLabel(ids[i]);
        if (i > 0) h.detail = "NMSE 1.184   local CCA 0.279 [-0.168, 0.727]";
        h.viewport = cells[i];
        heads.push_back(h);
    }
    return heads;
}

}  // namespace

TEST(Layout, HeadLabelsStayInTheirCellsAndNeverOverlapAt1000x700And1600x900) {
    ImGuiFont font;
    for (const auto& [w, h] : {std::pair{1000, 700}, std::pair{1600, 900}, std::pair{640, 480}}) {
        const std::vector<LabelledViewport> heads = sevenHeads(w, h);
        std::vector<Rect> rects;
        for (const LabelledViewport& head : heads) {
            const std::array<float, 4> r = HeadsView::labelRect(head, 1.0f);
            rects.push_back({r[0], r[1], r[2], r[3]});
            EXPECT_LE(r[0] + r[2], float(head.viewport.x + head.viewport.width)) << head.id << " at " << w << "x" << h;
            EXPECT_LE(r[1] + r[3], float(head.viewport.y + head.viewport.height)) << head.id << " at " << w << "x" << h;
        }
        for (std::size_t a = 0; a < rects.size(); ++a)
            for (std::size_t b = a + 1; b < rects.size(); ++b)
                EXPECT_FALSE(rects[a].overlaps(rects[b])) << heads[a].id << " and " << heads[b].id << " at " << w << "x" << h;
    }
    // A wide cell keeps the numbers on one line, a narrow one breaks them, never cutting a number.
    LabelledViewport head = sevenHeads(1600, 900)[1];
    EXPECT_EQ(HeadsView::labelLines(head, 380, textWidth).size(), 2u);
    const std::vector<std::string> narrow = HeadsView::labelLines(head, 240, textWidth);
    ASSERT_EQ(narrow.size(), 3u);
    EXPECT_EQ(narrow[1], "NMSE 1.184");
    EXPECT_EQ(narrow[2], "local CCA 0.279 [-0.168, 0.727]");
}

TEST(Layout, APlotsLegendTitleAndTicksNeverLieOverItsCurves) {
    for (float width : {300.0f, 520.0f, 900.0f}) {
        const PlotLayout p = plotLayout({10, 20, width, 200}, 13, 30, true, 170);
        EXPECT_FALSE(p.legend.overlaps(p.area)) << width;
        EXPECT_FALSE(p.title.overlaps(p.area)) << width;
        EXPECT_FALSE(p.yTicks.overlaps(p.area)) << width;
        EXPECT_FALSE(p.xTicks.overlaps(p.area)) << width;
        EXPECT_LE(p.legend.right(), 10 + width) << width;
        EXPECT_GT(p.area.w, 0.5f * width - 40) << "the curves keep most of the plot";
    }
    EXPECT_EQ(niceTicks(58.5, 68.8, 4), (std::vector<double>{60, 65}));
    EXPECT_EQ(niceTicks(0, 6.7, 4), (std::vector<double>{0, 2, 4, 6}));
    EXPECT_EQ(fitText("local CCA (sequence) vs ground truth", 10 * 7.0f, [](const std::string& s) { return 7.0f * float(s.size()); }),
              "local CC..");
}

TEST(Layout, EverySystemsLabelColourHasAtLeastFourAndAHalfToOneContrast) {
    ImGuiFont font;
    ImGui::StyleColorsDark();
    const unsigned background = panelBackground();
    for (const SystemInfo& s : systemRegistry()) {
        SystemTrack t;
        t.id = s.id;
        const unsigned colour = systemColour(t), text = readableOn(colour, background);
        EXPECT_GE(contrastRatio(text, background), 4.5) << s.id;
        if (contrastRatio(colour, background) >= 4.5) {
            EXPECT_EQ(text, colour) << s.id << " already reads: kept";
        }
    }
    EXPECT_NEAR(contrastRatio(IM_COL32_WHITE, IM_COL32_BLACK), 21.0, 1e-9);
    EXPECT_NEAR(contrastRatio(IM_COL32(119, 119, 119, 255), IM_COL32_WHITE), 4.48, 0.01) << "WCAG's #777 on white";
}
