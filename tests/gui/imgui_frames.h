// Dear ImGui without a window for the GUI's unit tests: a context with its font atlas built,
// fed mouse states frame by frame as the GLFW backend would.
#pragma once
#include <imgui.h>

namespace headmotion::gui::test {

struct ImGuiFrames {
    ImGuiFrames() {
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr;
        io.DisplaySize = ImVec2(1280, 900);
        unsigned char* pixels = nullptr;
        int w = 0, h = 0;
        io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // NewFrame needs the atlas built
    }
    ~ImGuiFrames() { ImGui::DestroyContext(); }

    // One frame with the pointer at (x, y) and `button` held (-1: none); `ui` runs inside it.
    template <class F>
    void frame(float x, float y, int button, bool shift, F&& ui) {
        ImGuiIO& io = ImGui::GetIO();
        io.DeltaTime = 1.0f / 60.0f;
        io.MousePos = ImVec2(x, y);
        for (int b = 0; b < 3; ++b) io.MouseDown[b] = b == button;
        io.KeyShift = shift;
        ImGui::NewFrame();
        ui();
        ImGui::Render();
    }
};

}  // namespace headmotion::gui::test
