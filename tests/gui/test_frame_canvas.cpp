// FrameCanvas on OSMesa: a frame composed from the kept canvas, redrawn only where DrawDamage
// found a change, is the same picture, pixel for pixel, as one drawn from scratch.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "frame_canvas.h"
#include "gl.h"
#include "heads_target.h"
#include "osmesa_context.h"

namespace headmotion::gui {
namespace {

constexpr int W = 640, H = 400;
const render::Viewport kArea{0, 0, W, 230};

// A panel under the heads with a moving playhead and clock, and a label over the heads.
void ui(int frame) {
    ImGui::SetNextWindowPos(ImVec2(0, 230));
    ImGui::SetNextWindowSize(ImVec2(W, H - 230));
    ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoSavedSettings);
    ImDrawList* d = ImGui::GetWindowDrawList();
    d->AddRectFilled(ImVec2(40, 270), ImVec2(600, 380), IM_COL32(30, 30, 40, 255));
    for (int i = 0; i < 40; ++i) d->AddLine(ImVec2(40 + 14.0f * i, 320), ImVec2(54 + 14.0f * i, 330 + (i % 5)), IM_COL32(200, 100, 50, 255), 1.5f);
    const float x = 60.0f + 9.5f * float(frame);
    d->AddLine(ImVec2(x, 270), ImVec2(x, 380), IM_COL32(255, 255, 255, 255), 2.0f);
    ImGui::Text("t = %.2f s", 0.04 * frame);
    ImGui::End();
    ImGui::GetBackgroundDrawList()->AddText(ImVec2(20.0f + 3.0f * float(frame), 20), IM_COL32(255, 255, 255, 255), "groundtruth");
}

// The heads' picture: the background with a box standing in for a head, moved by `shift`.
void drawHeads(HeadsTarget& heads, int shift) {
    heads.begin(kArea.width, kArea.height, {float(shift)}, glm::vec3(0.16f, 0.17f, 0.19f));
    glEnable(GL_SCISSOR_TEST);
    glScissor(100 + shift, 50, 120, 140);
    glClearColor(0.8f, 0.6f, 0.5f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    heads.finish({{100 + shift, 40, 120, 140}});
}

std::vector<std::uint8_t> pixels(unsigned fbo) {
    std::vector<std::uint8_t> rgba(std::size_t(W) * H * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    return rgba;
}

TEST(FrameCanvas, AFrameRedrawnOnlyWhereItChangedEqualsAFullRedraw) {
    render::OsMesaContext gl;
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplOpenGL3_Init("#version 330 core");
    {
        render::OffscreenTarget kept(W, H, 0), fresh(W, H, 0);
        HeadsTarget heads(render::AntiAliasing::kNone);
        FrameCanvas canvas;
        for (int frame = 0; frame < 8; ++frame) {
            ImGuiIO& io = ImGui::GetIO();
            io.DisplaySize = ImVec2(float(W), float(H));
            io.DeltaTime = 1.0f / 30.0f;
            ImGui_ImplOpenGL3_NewFrame();
            ImGui::NewFrame();
            ui(frame);
            ImGui::Render();
            if (frame == 0 || frame == 5) drawHeads(heads, frame);  // the heads move now and then
            canvas.compose(heads, kArea, *ImGui::GetDrawData(), W, H, kept.drawFramebuffer());
            long long redrawn = 0;
            for (const render::Viewport& r : canvas.redrawn()) redrawn += (long long)r.width * r.height;
            if (frame >= 2) { EXPECT_LT(redrawn, (H - kArea.height) * W / 4) << "frame " << frame << ": most of the panel redrawn"; }
            FrameCanvas scratch;
            scratch.compose(heads, kArea, *ImGui::GetDrawData(), W, H, fresh.drawFramebuffer());
            ASSERT_EQ(pixels(kept.drawFramebuffer()), pixels(fresh.drawFramebuffer())) << "frame " << frame;
        }
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
}

}  // namespace
}  // namespace headmotion::gui
