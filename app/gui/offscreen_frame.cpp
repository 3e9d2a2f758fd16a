#include "offscreen_frame.h"

#include <memory>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "frame.h"
#include "frame_canvas.h"
#include "gl.h"
#include "screenshot.h"

namespace headmotion::gui {

namespace {

// A plain colour + depth framebuffer the size of the picture (a headless context has a tiny one or none).
struct OffscreenFramebuffer {
    unsigned fbo = 0, colour = 0, depth = 0;
    OffscreenFramebuffer(int w, int h) {
        glGenRenderbuffers(1, &colour);
        glBindRenderbuffer(GL_RENDERBUFFER, colour);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
    ~OffscreenFramebuffer() {
        glDeleteFramebuffers(1, &fbo);
        glDeleteRenderbuffers(1, &colour);
        glDeleteRenderbuffers(1, &depth);
    }
};

}  // namespace

bool saveOffscreenFrame(AppState& app, double t, const std::string& head, double lod, int width, int height, const std::string& path,
                        std::FILE* layout) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    applyStyle();
    ImGui_ImplOpenGL3_Init("#version 330 core");
    bool saved = false;
    {
        OffscreenFramebuffer target(width, height);
        HeadLook look;
        look.path = head;
        look.lod = lod;
        std::unique_ptr<HeadsView> heads = openHeads(app, look);
        HeadsTarget headsTarget(app.antiAliasing);
        FrameCanvas canvas;
        app.antiAliasingLine = headsTarget.antiAliasingLine();
        DrawnFrame drawn;
        // ImGui lays windows out over a couple of frames (sizes are known after the first).
        for (int frame = 0; frame < 3; ++frame) {
            ImGuiIO& io = ImGui::GetIO();
            io.DisplaySize = ImVec2(float(width), float(height));
            io.DeltaTime = 1.0f / 30.0f;
            ImGui_ImplOpenGL3_NewFrame();
            ImGui::NewFrame();
            drawn = drawFrame(app, t, heads.get(), headsTarget, width, height, 1.0f);
            ImGui::Render();
            canvas.compose(headsTarget, drawn.headsArea, *ImGui::GetDrawData(), width, height, target.fbo);
        }
        glFinish();
        saved = saveScreenshot(path, width, height, drawn.heads, target.fbo, layout);
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    return saved;
}

}  // namespace headmotion::gui
