// The heads' camera from the mouse, without a window: ImGui fed mouse states frame by frame as
// the GLFW backend would, HeadsView::handleMouse as drawFrame calls it, and the panel's "frame
// head" button clicked. Measured where it matters: the head's projected centre in its cell.
#include <gtest/gtest.h>

#include <imgui.h>

#include "app_state.h"
#include "compose.h"
#include "head_model.h"
#include "heads_view.h"
#include "panels.h"
#include "imgui_frames.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::gui;
using namespace headmotion::test;
using headmotion::gui::test::ImGuiFrames;

namespace {


}  // namespace

TEST(CameraInput, RightDragPansTheHeadWithThePointerAndFrameHeadRestoresIt) {
    TempDir dir;
    writeTestAvatar(dir.file("avatar.glb"));
    const render::Bounds head = render::loadHeadModel(dir.file("avatar.glb")).headBounds;
    const render::Viewport area{0, 0, 1280, 720};
    const render::Viewport cell = render::gridLayout(4, area.width, area.height)[3];
    auto centreOnScreen = [&](const OrbitCamera& c) {
        return render::projectToPixels(HeadsView::camera(head, c, cell), head.centre(), cell.width, cell.height);
    };

    ImGuiFrames imgui;
    OrbitCamera camera;
    const glm::vec2 framed = centreOnScreen(camera);
    EXPECT_NEAR(framed.x, cell.width / 2.0f, 0.01f);
    EXPECT_NEAR(framed.y, cell.height / 2.0f, 0.01f);
    auto mouse = [&](float x, float y, int button, bool shift = false) {
        imgui.frame(x, y, button, shift, [&] { HeadsView::handleMouse(camera, area, cell.height, 1.0f); });
    };

    // Right-drag by (40, 30) pixels: the head follows the pointer, the orbit stays.
    mouse(700, 500, -1);
    mouse(700, 500, 1);
    mouse(740, 530, 1);
    mouse(740, 530, -1);
    const glm::vec2 panned = centreOnScreen(camera);
    EXPECT_NEAR(panned.x - framed.x, 40.0f, 0.05f);
    EXPECT_NEAR(panned.y - framed.y, 30.0f, 0.05f);
    EXPECT_EQ(camera.yaw, 0.0f);
    EXPECT_EQ(camera.pitch, 0.0f);
    // Shift+drag pans too (one-button touchpads); a plain drag orbits and leaves the pan.
    mouse(740, 530, 0, true);
    mouse(730, 530, 0, true);
    mouse(730, 530, -1);
    EXPECT_NEAR(centreOnScreen(camera).x - framed.x, 30.0f, 0.05f);
    const glm::vec2 pan = camera.pan;
    mouse(730, 530, 0);
    mouse(760, 510, 0);
    mouse(760, 510, -1);
    EXPECT_NE(camera.yaw, 0.0f);
    EXPECT_NE(camera.pitch, 0.0f);
    EXPECT_EQ(camera.pan, pan);
    // The wheel zooms, and the panned head stays where it was put (pan is in cell heights).
    imgui.frame(760, 510, -1, false, [&] {
        ImGui::GetIO().MouseWheel = 2.0f;
        HeadsView::handleMouse(camera, area, cell.height, 1.0f);
    });
    EXPECT_GT(camera.zoom, 1.1f);
    EXPECT_NEAR(centreOnScreen(camera).x - framed.x, 30.0f, 0.05f);
    EXPECT_NEAR(centreOnScreen(camera).y - framed.y, 30.0f, 0.05f);

    // The "frame head" button: hover, press, release over it.
    ImVec2 button;
    auto panel = [&](float x, float y, int held) {
        imgui.frame(x, y, held, false, [&] {
            ImGui::SetNextWindowPos(ImVec2(0, 730));
            ImGui::SetNextWindowSize(ImVec2(420, 160));
            ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoDecoration);
            button = ImGui::GetCursorScreenPos();
            drawCameraControls(camera);
            ImGui::End();
        });
    };
    panel(0, 0, -1);
    ASSERT_GT(button.y, 730.0f);
    const float bx = button.x + 6, by = button.y + 6;
    panel(bx, by, -1);
    panel(bx, by, 0);
    EXPECT_NE(camera.zoom, 1.0f) << "a press alone does nothing";
    panel(bx, by, -1);
    EXPECT_EQ(camera.yaw, 0.0f);
    EXPECT_EQ(camera.pitch, 0.0f);
    EXPECT_EQ(camera.zoom, 1.0f);
    EXPECT_EQ(camera.pan, glm::vec2(0.0f));
    EXPECT_EQ(centreOnScreen(camera), framed);
}

TEST(CameraInput, PanNeedsThePointerOverTheHeads) {
    ImGuiFrames imgui;
    OrbitCamera camera;
    const render::Viewport area{0, 0, 640, 360};
    for (int button : {-1, 1, 1, -1})
        imgui.frame(button < 0 ? 700.0f : 720.0f, 400.0f, button, false, [&] { HeadsView::handleMouse(camera, area, 360, 1.0f); });
    EXPECT_EQ(camera.pan, glm::vec2(0.0f));
}

// A press right after a fast pointer jump (the window saw no motion in between): the view turns
// by the drag from where the button went down, never by the jump.
TEST(CameraInput, ADragAfterAPointerJumpTurnsTheViewByTheDragAlone) {
    ImGuiFrames imgui;
    OrbitCamera camera;
    const render::Viewport area{0, 0, 1280, 720};
    auto mouse = [&](float x, float y, int button) { imgui.frame(x, y, button, false, [&] { HeadsView::handleMouse(camera, area, 360, 1.0f); }); };
    mouse(100, 100, -1);
    mouse(600, 400, 0);  // jumped 500 x 300 pixels and pressed in the same frame
    EXPECT_EQ(camera.yaw, 0.0f);
    EXPECT_EQ(camera.pitch, 0.0f);
    mouse(630, 410, 0);
    mouse(630, 410, -1);
    EXPECT_FLOAT_EQ(camera.yaw, -0.30f);
    EXPECT_FLOAT_EQ(camera.pitch, 0.10f);
    // Released: moving the pointer does nothing; the next drag starts from the view it left.
    mouse(900, 100, -1);
    mouse(900, 100, 0);
    mouse(880, 100, 0);
    mouse(880, 100, -1);
    EXPECT_FLOAT_EQ(camera.yaw, -0.10f);
    EXPECT_FLOAT_EQ(camera.pitch, 0.10f);
}
