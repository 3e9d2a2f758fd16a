// DrawDamage: which rectangles of the window a frame of ImGui changes.
#include <gtest/gtest.h>

#include <imgui.h>

#include "draw_damage.h"
#include "frame_canvas.h"
#include "imgui_frames.h"

namespace headmotion::gui {
namespace {

using render::Viewport;

// A window with a static panel (a filled plot, a line of text) and a playhead at `x`.
void panel(float x, const char* text = "t = 1.00 s") {
    ImGui::SetNextWindowPos(ImVec2(0, 500));
    ImGui::SetNextWindowSize(ImVec2(1280, 400));
    ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoSavedSettings);
    ImDrawList* d = ImGui::GetWindowDrawList();
    d->AddRectFilled(ImVec2(100, 600), ImVec2(1200, 850), IM_COL32(30, 30, 40, 255));
    for (int i = 0; i < 50; ++i) d->AddLine(ImVec2(100 + 22.0f * i, 700), ImVec2(122 + 22.0f * i, 720 + (i % 7)), IM_COL32(200, 100, 50, 255), 1.5f);
    d->AddLine(ImVec2(x, 600), ImVec2(x, 850), IM_COL32(255, 255, 255, 255), 2.0f);
    ImGui::TextUnformatted(text);
    ImGui::End();
}

bool inside(const Viewport& outer, float x0, float y0, float x1, float y1) {
    return outer.x <= x0 && outer.y <= y0 && outer.x + outer.width >= x1 && outer.y + outer.height >= y1;
}

long long area(const std::vector<Viewport>& rs) {
    long long a = 0;
    for (const Viewport& r : rs) a += (long long)r.width * r.height;
    return a;
}

TEST(DrawDamage, FirstFrameIsEverythingThenAnUnchangedFrameIsNothing) {
    test::ImGuiFrames imgui;
    DrawDamage damage;
    std::vector<Viewport> first, second, third;
    imgui.frame(-1, -1, -1, false, [] { panel(300); });
    first = damage.update(*ImGui::GetDrawData());
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first[0].width, 1280);
    EXPECT_EQ(first[0].height, 900);
    imgui.frame(-1, -1, -1, false, [] { panel(300); });
    second = damage.update(*ImGui::GetDrawData());
    imgui.frame(-1, -1, -1, false, [] { panel(300); });
    third = damage.update(*ImGui::GetDrawData());
    EXPECT_TRUE(third.empty()) << third.size() << " rects, " << area(third) << " pixels";
    damage.invalidate();
    imgui.frame(-1, -1, -1, false, [] { panel(300); });
    EXPECT_EQ(area(damage.update(*ImGui::GetDrawData())), 1280LL * 900);
}

TEST(DrawDamage, AMovedPlayheadDamagesItsOldAndNewPlaceOnly) {
    test::ImGuiFrames imgui;
    DrawDamage damage;
    for (int i = 0; i < 2; ++i) {
        imgui.frame(-1, -1, -1, false, [] { panel(300); });
        damage.update(*ImGui::GetDrawData());
    }
    imgui.frame(-1, -1, -1, false, [] { panel(340); });
    const std::vector<Viewport> moved = damage.update(*ImGui::GetDrawData());
    ASSERT_FALSE(moved.empty());
    bool oldCovered = false, newCovered = false;
    for (const Viewport& r : moved) {
        oldCovered |= inside(r, 299, 600, 301, 850);
        newCovered |= inside(r, 339, 600, 341, 850);
    }
    EXPECT_TRUE(oldCovered && newCovered);
    EXPECT_LT(area(moved), 60LL * 260) << "more than the playhead's strip";
}

TEST(DrawDamage, ChangedTextDamagesTheText) {
    test::ImGuiFrames imgui;
    DrawDamage damage;
    for (int i = 0; i < 2; ++i) {
        imgui.frame(-1, -1, -1, false, [] { panel(300, "t = 1.00 s"); });
        damage.update(*ImGui::GetDrawData());
    }
    imgui.frame(-1, -1, -1, false, [] { panel(300, "t = 1.04 s"); });
    const std::vector<Viewport> changed = damage.update(*ImGui::GetDrawData());
    ASSERT_FALSE(changed.empty());
    EXPECT_LT(area(changed), 200LL * 40);
    for (const Viewport& r : changed) EXPECT_GE(r.y, 495) << "above the panel";
}

TEST(DrawDamage, MergeJoinsTouchingBoxesAndKeepsAtMostTheLimit) {
    const std::vector<Viewport> two = DrawDamage::merge({{0, 0, 10, 10}, {12, 0, 10, 10}, {500, 500, 5, 5}}, 6);
    ASSERT_EQ(two.size(), 2u);
    EXPECT_EQ(two[0].x, 0);
    EXPECT_EQ(two[0].width, 22);
    std::vector<Viewport> many;
    for (int i = 0; i < 20; ++i) many.push_back({i * 100, i * 40, 4, 4});
    const std::vector<Viewport> merged = DrawDamage::merge(many, 6);
    EXPECT_EQ(merged.size(), 6u);
    for (const Viewport& b : many) {  // every box is still inside one rectangle
        bool covered = false;
        for (const Viewport& r : merged) covered |= inside(r, float(b.x), float(b.y), float(b.x + b.width), float(b.y + b.height));
        EXPECT_TRUE(covered) << b.x << "," << b.y;
    }
}

TEST(FrameCanvas, SubtractRectLeavesThePartsOutside) {
    const std::vector<Viewport> parts = subtractRect({{0, 0, 100, 100}}, {0, 0, 100, 60});
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].y, 60);
    EXPECT_EQ(parts[0].height, 40);
    EXPECT_EQ(area(subtractRect({{0, 0, 100, 100}}, {25, 25, 50, 50})), 10000 - 2500);
    EXPECT_EQ(area(subtractRect({{0, 0, 10, 10}}, {50, 50, 5, 5})), 100);
}

}  // namespace
}  // namespace headmotion::gui
