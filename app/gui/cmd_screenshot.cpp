// `headmotion screenshot`: the GUI's own picture (frame.h, the same UI code as headmotion-gui)
// rendered headless through OSMesa into an offscreen framebuffer and saved as PNG.
#include <cstdio>
#include <memory>
#include <string>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "app_state.h"
#include "commands.h"
#include "frame.h"
#include "gl.h"
#include "headmotion/error.h"
#include "osmesa_context.h"
#include "screenshot.h"

namespace headmotion::cli {

namespace {

// A plain colour + depth framebuffer the size of the picture (the OSMesa default one is tiny).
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

int runScreenshot(const Args& args) {
    int width = 1600, height = 900;
    parseFrameSize("screenshot", args.get("size", "1600x900"), 240, false, width, height);
    const std::string out = args.get("out");

    gui::AppState app;
    // Errors in the folder are the command's errors (exit 2), not messages in a picture.
    app.session = gui::loadExperiment(args.get("experiment"), args.get("audio", ""));
    gui::computeMetrics(app.session);
    app.folderBox = args.get("experiment");
    const double t = args.number("time", app.session.start);
    if (t < app.session.start || t > app.session.end) {
        char span[96];
        std::snprintf(span, sizeof span, "%.2f s .. %.2f s", app.session.start, app.session.end);
        throw UsageError("--time " + args.get("time") + " is outside the experiment's timeline (" + span + ")");
    }
    app.clock = std::make_unique<gui::SilentClock>(app.session.start, app.session.end);
    app.clock->seek(t);
    app.loopFrom = app.loopTo = app.session.start;
    app.gain = float(args.number("gain", 1.0));

    render::OsMesaContext gl;
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    gui::applyStyle();
    ImGui_ImplOpenGL3_Init("#version 330 core");
    bool saved = false;
    {
        OffscreenFramebuffer target(width, height);
        std::unique_ptr<gui::HeadsView> heads = gui::openHeads(app, args.get("head", ""), args.number("lod", -1));
        gui::HeadsTarget headsTarget;
        std::vector<gui::LabelledViewport> drawn;
        // ImGui lays windows out over a couple of frames (sizes are known after the first).
        for (int frame = 0; frame < 3; ++frame) {
            ImGuiIO& io = ImGui::GetIO();
            io.DisplaySize = ImVec2(float(width), float(height));
            io.DeltaTime = 1.0f / 30.0f;
            ImGui_ImplOpenGL3_NewFrame();
            ImGui::NewFrame();
            drawn = gui::drawFrame(app, t, heads.get(), headsTarget, width, height, 1.0f, target.fbo);
            ImGui::Render();
            glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
            glViewport(0, 0, width, height);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        }
        glFinish();
        saved = gui::saveScreenshot(out, width, height, drawn, target.fbo);
        for (const std::string& e : app.errors) std::fprintf(stderr, "warning: %s\n", e.c_str());
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    if (!saved) throw InputError(out + ": cannot write the screenshot");
    return 0;
}

}  // namespace

Command screenshotCommand() {
    return {{"screenshot",
             "the GUI's picture of a finished experiment at one time, rendered headless (OSMesa) to PNG",
             {
                 {"experiment", "DIR", "a folder written by `headmotion experiment`"},
                 {"time", "T", "seconds on the timeline (default: its start)"},
                 {"audio", "A.wav", "the audio, when the folder's config.json names none"},
                 {"head", "H.glb", "the head (default: the ICT head from the assets, else the fallback head)"},
                 {"lod", "RATIO", "triangle ratio of the head mesh (default: chosen for the number of heads)"},
                 {"gain", "G", "motion gain (default 1)"},
                 {"size", "WxH", "picture size in pixels (default 1600x900)"},
                 {"out", "P.png", "the PNG to write"},
             }},
            runScreenshot};
}

}  // namespace headmotion::cli
