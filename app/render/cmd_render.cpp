// headmotion render: the heads of several systems side by side, driven by their motion CSVs,
// with the jaw following the audio energy, to an H.264 MP4 with the audio muxed in (or a PNG
// sequence when --out is a folder). Headless: OSMesa, llvmpipe.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "../cli/commands.h"
#include "assets.h"
#include "compose.h"
#include "head_model.h"
#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/table.h"
#include "osmesa_context.h"
#include "renderer.h"
#include "video_writer.h"

namespace headmotion::cli {
namespace {

namespace fs = std::filesystem;
using namespace headmotion::render;

std::string lowerCase(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

void parseSize(const std::string& s, int& w, int& h) {
    const std::size_t x = s.find('x');
    char* end = nullptr;
    if (x != std::string::npos) {
        w = int(std::strtol(s.c_str(), &end, 10));
        if (end == s.c_str() + x) {
            h = int(std::strtol(s.c_str() + x + 1, &end, 10));
            if (*end == '\0' && w >= 16 && h >= 16 && w <= 8192 && h <= 8192 && w % 2 == 0 && h % 2 == 0) return;
        }
    }
    throw UsageError("headmotion render: --size needs WIDTHxHEIGHT, even numbers from 16 to 8192, got '" + s + "'");
}

glm::vec3 parsePivot(const std::string& s) {
    glm::vec3 p;
    if (std::sscanf(s.c_str(), "%f,%f,%f", &p.x, &p.y, &p.z) != 3 || !std::isfinite(p.x + p.y + p.z))
        throw UsageError("headmotion render: --pivot needs X,Y,Z in model units, got '" + s + "'");
    return p;
}

int runRender(const Args& args) {
    // ---- options ----
    int width = 1280, height = 720;
    parseSize(args.get("size", "1280x720"), width, height);
    const long fps = args.integer("fps", 25);
    if (fps < 1 || fps > 240) throw UsageError("headmotion render: --fps must be 1..240");
    const double gain = args.number("gain", 1.0);
    const std::string out = args.get("out");
    const std::vector<std::string> motionArgs = args.all("motion");
    if (motionArgs.empty()) throw UsageError("headmotion render: give at least one --motion NAME=FILE.csv");
    const std::string layout = args.get("layout", motionArgs.size() == 1 ? "single" : "grid");
    if (layout != "grid" && layout != "single") throw UsageError("headmotion render: --layout is grid or single");
    if (layout == "single" && motionArgs.size() != 1) throw UsageError("headmotion render: --layout single takes exactly one --motion");
    const bool toMp4 = lowerCase(fs::path(out).extension().string()) == ".mp4";
    if (!toMp4 && fs::path(out).has_extension() && !fs::is_directory(out))
        throw UsageError("headmotion render: --out must end in .mp4 or name a folder for PNG frames, got '" + out + "'");

    // ---- inputs (all checked before any output is made) ----
    const SpeechAudio speech = loadSpeech(args.get("audio"));
    double duration = speech.original.duration();
    if (args.has("duration")) {
        const double d = args.number("duration", duration);
        if (d <= 0) throw UsageError("headmotion render: --duration must be positive");
        duration = std::min(duration, d);
    }
    const long frames = std::max(1L, long(std::llround(duration * double(fps))));
    std::vector<MotionClip> clips;
    for (const std::string& m : motionArgs) {
        const std::size_t eq = m.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
            throw UsageError("headmotion render: --motion needs NAME=FILE.csv, got '" + m + "'");
        MotionClip clip = readMotionClip(m.substr(0, eq), m.substr(eq + 1));
        // The motion must cover the whole take (up to one video frame short at the end).
        if (clip.end() + 1.0 / double(fps) < duration - 1e-9) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "motion ends at %.3f s, shorter than the audio (%.3f s)", clip.end(), duration);
            failInput(clip.path, "", buf);
        }
        if (clip.times.front() > 1.0 / double(fps) + 1e-9) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "motion starts at %.3f s, after the audio starts (0 s)", clip.times.front());
            failInput(clip.path, atFrame(0), buf);
        }
        clips.push_back(std::move(clip));
    }
    LoadOptions load;
    load.headNodeName = args.get("head-node", "");
    if (args.has("pivot")) {
        load.hasPivot = true;
        load.pivot = parsePivot(args.get("pivot"));
    }
    const std::string headPath = args.has("head") ? args.get("head") : defaultHeadPath(args.get("assets", ""));
    const HeadModel full = loadHeadModel(headPath, load);

    // Level of detail: llvmpipe's geometry stage is the cost, so several small heads use a
    // simplified mesh; one head (a close-up) keeps every triangle.
    const std::string lodArg = args.get("lod", "auto");
    double lod = 1.0;
    if (lodArg == "auto") {
        lod = clips.size() == 1 ? 1.0 : std::clamp(1.0 / double(clips.size()), 0.15, 0.5);
    } else {
        lod = args.number("lod", 1.0);
        if (lod <= 0.0 || lod > 1.0) throw UsageError("headmotion render: --lod is auto or a triangle ratio in (0, 1]");
    }
    const HeadModel model = lod < 1.0 ? simplifyHead(full, float(lod)) : full;

    // ---- render ----
    OsMesaContext context;
    HeadRenderer renderer(model, shaderDirectory());
    const long msaa = args.integer("msaa", 4);
    if (msaa < 0 || msaa > 16) throw UsageError("headmotion render: --msaa is 0..16 samples");
    OffscreenTarget target(width, height, int(msaa));
    const std::vector<Viewport> cells = gridLayout(int(clips.size()), width, height);
    std::vector<Camera> cameras;
    for (const Viewport& v : cells) cameras.push_back(frameHead(model.bounds, float(v.width) / float(v.height)));
    const std::vector<float> jaw = jawFromAudio(speech.analysis, double(fps), frames);

    std::unique_ptr<VideoWriter> video;
    if (toMp4) {
        Signal audio = speech.original;
        audio.samples.resize(std::min(audio.samples.size(), std::size_t(std::llround(duration * audio.rate)) * audio.channels));
        VideoSettings settings;
        settings.width = width;
        settings.height = height;
        settings.fps = int(fps);
        settings.preset = args.get("preset", "superfast");
        video = std::make_unique<VideoWriter>(out, settings, &audio);
    } else {
        ensureDirectory(out);
    }
    progress("render: " + std::to_string(clips.size()) + " head(s), " + std::to_string(model.triangleCount()) + " triangles each, " +
             std::to_string(frames) + " frames at " + std::to_string(fps) + " fps, " + glDescription());

    const auto start = std::chrono::steady_clock::now();
    std::vector<uint8_t> rgba;
    std::vector<HeadInstance> heads(clips.size());
    const int labelScale = std::max(2, std::min(4, cells.front().height / 110));
    for (long k = 0; k < frames; ++k) {
        const double t = double(k) / double(fps);
        for (std::size_t h = 0; h < clips.size(); ++h) {
            heads[h].viewport = cells[h];
            heads[h].camera = cameras[h];
            heads[h].pose.rotvec = clips[h].sample(t) * float(gain);
            heads[h].pose.jawOpen = jaw[k];
            heads[h].clear = false;
        }
        target.begin(heads.front().background);
        renderer.draw(heads, height);
        target.finish(rgba);
        drawSeparators(rgba, width, height, cells);
        for (std::size_t h = 0; h < clips.size(); ++h)
            drawLabel(rgba, width, height, cells[h].x + 4 * labelScale, cells[h].y + 4 * labelScale, clips[h].name, labelScale);
        if (video) {
            video->addFrame(rgba);
        } else {
            char name[32];
            std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
            writePng(out + name, width, height, rgba);
        }
        if ((k + 1) % 50 == 0 || k + 1 == frames) {
            const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            char buf[128];
            std::snprintf(buf, sizeof buf, "render: frame %ld/%ld, %.1f fps", k + 1, frames, double(k + 1) / secs);
            progress(buf);
        }
    }
    if (video) video->finish();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\n");
    std::printf("%s: %ld frames, %.2f s of video in %.2f s (%.2fx real time)\n", out.c_str(), frames, double(frames) / double(fps), secs,
                double(frames) / double(fps) / secs);
    return 0;
}

}  // namespace

Command renderCommand() {
    return {{"render",
             "render heads driven by motion CSVs to an H.264 MP4 with the audio (or PNG frames), headless",
             {
                 {"head", "H.glb", "the head (.glb/.gltf); default: the ICT head from the assets, else the fallback head"},
                 {"audio", "A.wav", "the take's audio: muxed into the video, and the jaw follows its energy"},
                 {"motion", "NAME=R.csv", "a system's head motion (time,rx,ry,rz at 100 Hz), labelled NAME; repeat for more heads", true},
                 {"layout", "grid|single", "heads side by side (default for several) or one head filling the frame"},
                 {"size", "WxH", "frame size in pixels (default 1280x720)"},
                 {"fps", "N", "video frame rate (default 25)"},
                 {"gain", "G", "multiply every rotation angle by G (default 1)"},
                 {"duration", "S", "render only the first S seconds"},
                 {"assets", "DIR", "asset folder searched first for the head (also $HEADMOTION_ASSETS)"},
                 {"head-node", "NAME", "the node the rotation applies to (default: Head, else Neck)"},
                 {"pivot", "X,Y,Z", "rotation centre for a mesh without a head node, in model units"},
                 {"lod", "auto|RATIO", "triangle ratio of the simplified mesh (auto: full for one head, fewer for a grid)"},
                 {"preset", "NAME", "x264 preset (default superfast)"},
                 {"msaa", "N", "multisampling samples (default 4)"},
                 {"out", "V.mp4|DIR", "the MP4 to write, or a folder for frame_NNNNN.png"},
             }},
            runRender};
}

}  // namespace headmotion::cli
