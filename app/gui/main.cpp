// headmotion-gui: the systems' heads side by side with the take's audio, the timeline and the
// metric plots (GLFW + Dear ImGui 1.86 + the project's renderer, linked against libGL).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "gl.h"  // before GLFW, so it does not include an older GL header first
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "app_state.h"
#include "benchmark_meter.h"
#include "frame_canvas.h"
#include "headmotion/error.h"
#include "headmotion/table.h"
#include "frame.h"
#include "gl_loader.h"
#include "key_events.h"
#include "options.h"
#include "panels.h"
#include "quiet_stderr.h"
#include "screenshot.h"

using namespace headmotion;
using namespace headmotion::gui;

namespace {

// What the window's callbacks reach through glfwGetWindowUserPointer.
struct WindowInputs {
    AppState* app;
    KeyEvents keys;
    GLFWkeyfun imguiKey;  // ImGui's backend's key callback, which ours calls first
    HeldReleases releases;  // of keys pressed since the last frame, given to ImGui after it
};

// "?" is Shift+/ on the layouts GLFW names keys by (US); F1 and H work on any.
std::optional<Key> playbackKey(int glfwKey, int mods) {
    switch (glfwKey) {
    case GLFW_KEY_SPACE: return Key::Space;
    case GLFW_KEY_LEFT: return Key::Left;
    case GLFW_KEY_RIGHT: return Key::Right;
    case GLFW_KEY_L: return Key::L;
    case GLFW_KEY_F1:
    case GLFW_KEY_H: return Key::Help;
    case GLFW_KEY_SLASH: return (mods & GLFW_MOD_SHIFT) ? std::optional<Key>(Key::Help) : std::nullopt;
    case GLFW_KEY_ESCAPE: return Key::Escape;
    default: return std::nullopt;
    }
}

// Loads what the command line names; failures go to the window's messages.
void openInputs(AppState& app, const Options& o) {
    app.audioOption = o.audio;
    app.alphaSweepThreads = o.threads;
    app.localCcaFit = o.localCcaFit;
    app.externalSystems = o.systems;
    app.gain = float(o.strength.gain);
    app.smooth = float(o.strength.smoothSeconds);
    app.take.outDir = o.out;
    app.take.split = o.split;
    app.take.quick = o.quick;
    app.take.configPath = o.config;
    app.autoplay = o.play || o.frames > 0 || o.seconds > 0 || o.benchmark > 0;
    if (!o.takeAudio.empty()) {
        app.take.audio = o.takeAudio;
        app.take.motion = o.takeMotion;
        app.take.replace = o.outGiven;  // named on the command line, as `headmotion experiment --out`
        app.runExperiment();
        app.take.replace = false;
    }
    if (!o.experiment.empty()) app.openExperiment(o.experiment);
    for (const auto& [name, file] : o.motions) {
        try {
            addMotion(app.session, name, file);
        } catch (const std::exception& e) {
            app.report(e.what());
        }
    }
    if (o.experiment.empty() && !o.audio.empty()) {
        try {
            setAudio(app.session, o.audio);
        } catch (const std::exception& e) {
            app.report(e.what());
        }
    }
    computeMetrics(app.session);
    app.resetClock();
    app.liveControl.from = o.liveFrom;
    app.liveControl.play = o.livePlay;
    app.liveControl.device = o.inputDevice;
    app.liveControl.record = o.record;
    app.liveControl.postfilter = o.livePostfilter;
    if (o.lookahead >= 0) app.liveControl.lookahead = o.lookahead;
    if (o.live || !o.liveFrom.empty()) app.startLive();
    else if (app.autoplay) app.clock->play();
}

int runGui(const Options& o) {
    if (!glfwInit()) throw std::runtime_error("cannot initialise GLFW (no display? try xvfb-run)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_SAMPLES, 0);  // the heads have their own MSAA target (heads_target.h)
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, "headmotion", nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        throw std::runtime_error("cannot open a 3.3 core OpenGL window");
    }
    glfwMakeContextCurrent(window);
    render::loadGl(glfwGetProcAddress, "GLFW");  // our GL calls (gl.h); ImGui's backend loads its own
    glfwSwapInterval(o.frames > 0 || o.seconds > 0 || o.benchmark > 0 ? 0 : 1);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    applyStyle();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");

    AppState app;
    app.antiAliasing = o.antiAliasing;
    WindowInputs inputs{&app, {}, nullptr, {}};
    glfwSetWindowUserPointer(window, &inputs);
    glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
        auto* in = static_cast<WindowInputs*>(glfwGetWindowUserPointer(w));
        in->app->dropped(std::vector<std::string>(paths, paths + count));
    });
    // Keys as events, so a tap inside one frame still counts: ours replaces the key callback
    // ImGui's backend installed above and calls it first (its Shutdown puts back the one before it).
    inputs.imguiKey = glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int scancode, int action, int mods) {
        auto* in = static_cast<WindowInputs*>(glfwGetWindowUserPointer(w));
        if (action == GLFW_PRESS) in->releases.pressed(key);
        const bool held = action == GLFW_RELEASE && in->releases.hold({key, scancode, mods});
        if (in->imguiKey && !held) in->imguiKey(w, key, scancode, action, mods);
        if (const std::optional<Key> k = playbackKey(key, mods))
            in->keys.push({*k, action == GLFW_PRESS ? KeyAction::Press : action == GLFW_REPEAT ? KeyAction::Repeat : KeyAction::Release,
                           (mods & GLFW_MOD_SHIFT) != 0});
    });
    openInputs(app, o);
    const HeadLook look{.path = o.head, .lod = o.lod, .jawMorph = o.jawMorph, .blinks = {.enabled = o.blink}};
    std::unique_ptr<HeadsView> heads = openHeads(app, look);
    auto headsTarget = std::make_unique<HeadsTarget>(app.antiAliasing);
    auto canvas = std::make_unique<FrameCanvas>();
    app.antiAliasingLine = headsTarget->antiAliasingLine();
    if (!o.screenshot.empty() || o.benchmark > 0) std::fprintf(stderr, "%s\n", app.antiAliasingLine.c_str());  // runs that measure or save
    std::size_t lodHeads = headCount(app);
    std::unique_ptr<BenchmarkMeter> meter = o.benchmark > 0 ? std::make_unique<BenchmarkMeter>(o.benchmark) : nullptr;
    bool alphaAsked = o.alpha < 0;
    std::optional<std::chrono::steady_clock::time_point> countingSince;
    const auto started = std::chrono::steady_clock::now();
    struct ClockSample {
        long long sampledUs, swappedUs;  // when the playhead was read, when its picture was swapped in
        double playhead;
    };
    std::vector<ClockSample> clockLog;  // --clock-log
    int exitCode = 0;
    for (long frame = 1; !glfwWindowShouldClose(window);) {
        glfwPollEvents();
        app.update();
        if (!alphaAsked && app.alphaSweep && app.alphaSweep->ready()) {
            app.alpha.alpha = float(o.alpha);
            app.requestAlpha();
            alphaAsked = true;
        }
        if (o.lod < 0 && headCount(app) != lodHeads) {  // a new session: the mesh detail for its head count
            lodHeads = headCount(app);
            heads = openHeads(app, look);
        }
        if (o.benchmark > 0 && !app.live && !app.clock->playing()) app.clock->play();
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        handleKeys(app, inputs.keys);

        int fbWidth = 0, fbHeight = 0;
        glfwGetFramebufferSize(window, &fbWidth, &fbHeight);
        const ImVec2 windowSize = ImGui::GetIO().DisplaySize;
        const float pixelScale = windowSize.x > 0 ? float(fbWidth) / windowSize.x : 1.0f;
        const double t = app.live ? app.live->shownTime() : app.clock->time();
        const auto sampledAt = std::chrono::steady_clock::now();
        const DrawnFrame drawn = drawFrame(app, t, heads.get(), *headsTarget, fbWidth, fbHeight, pixelScale);

        ImGui::Render();
        for (const HeldReleases::Release& r : inputs.releases.frameDone())
            if (inputs.imguiKey) inputs.imguiKey(window, r.key, r.scancode, GLFW_RELEASE, r.mods);
        canvas->compose(*headsTarget, drawn.headsArea, *ImGui::GetDrawData(), fbWidth, fbHeight, 0);
        // --wait: frames count once the background work is done (or after 15 minutes).
        // (busy() until the result is opened: counting from the moment the run ends would start the
        // clock on the old session, a frame before the new one replaces it.)
        const bool working = app.experiment.busy() || (app.alphaSweep && app.alphaSweep->busy()) ||
                             (!alphaAsked && app.alphaSweep && !app.alphaSweep->failed());
        const bool waitOver = std::chrono::steady_clock::now() - started > std::chrono::minutes(15);
        const bool counting = !(o.wait && working && !waitOver);
        if (counting) {
            ++frame;
            if (!countingSince) {
                countingSince = std::chrono::steady_clock::now();
                if (o.seconds > 0) app.clock->seek(app.session.start);  // play the whole S seconds from the start
            }
        }
        if (meter && meter->frame()) break;
        const bool timeUp = o.seconds > 0 && countingSince &&
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - *countingSince).count() >= o.seconds;
        if ((o.frames > 0 && frame > o.frames) || timeUp) {
            if (!o.screenshot.empty()) exitCode = saveScreenshot(o.screenshot, fbWidth, fbHeight, drawn.heads) ? 0 : 2;
            std::printf("playhead %.3f s (span %.3f to %.3f s), %ld frames, %s clock, %lld audio frames played\n", t, app.session.start,
                        app.session.end, frame - 1, app.clock->audible() ? "portaudio" : "silent", app.clock->framesPlayed());
            break;
        }
        glfwSwapBuffers(window);
        if (app.live) app.live->presented(steadySeconds(), drawn.poses);
        const auto now = std::chrono::steady_clock::now();
        if (!o.clockLog.empty() && counting) {
            auto us = [](std::chrono::steady_clock::time_point p) {
                return (long long)std::chrono::duration_cast<std::chrono::microseconds>(p.time_since_epoch()).count();
            };
            clockLog.push_back({us(sampledAt), us(now), t});
        }
    }
    if (!o.clockLog.empty()) {
        // steady_clock is CLOCK_MONOTONIC here, the clock JACK's frame times are in.
        writeFileAtomically(o.clockLog, [&](std::ostream& out) {
            out << "sampled_us,swapped_us,playhead\n";
            char line[80];
            for (const ClockSample& c : clockLog) {
                std::snprintf(line, sizeof line, "%lld,%lld,%.6f\n", c.sampledUs, c.swappedUs, c.playhead);
                out << line;
            }
        });
    }
    app.stopLive();  // saves the take (--record) and prints the live numbers
    heads.reset();  // GL objects go before the context
    canvas.reset();
    headsTarget.reset();
    app.alphaSweep.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return exitCode;
}

}  // namespace

// Exit codes as in every headmotion command (docs/conventions.md): 1 a malformed option, 2 a
// file that refuses (the screenshot cannot be written), 3 anything else (no display, no OpenGL).
int main(int argc, char** argv) {
    try {
        bool help = false;
        const Options o = parseOptions(argc, argv, help);
        if (help) {
            std::fputs(usage().c_str(), stdout);
            return 0;
        }
        return runGui(o);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const InputError& e) {
        std::fprintf(stderr, "headmotion-gui: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "headmotion-gui: error: %s\n", e.what());
        return 3;
    }
}
