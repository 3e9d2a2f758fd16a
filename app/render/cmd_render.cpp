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
#include "gl.h"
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

glm::vec3 parsePivot(const std::string& s) {
    glm::vec3 p;
    if (std::sscanf(s.c_str(), "%f,%f,%f", &p.x, &p.y, &p.z) != 3 || !std::isfinite(p.x + p.y + p.z))
        throw UsageError("headmotion render: --pivot needs X,Y,Z in model units, got '" + s + "'");
    return p;
}

int runRender(const Args& args) {
    // ---- options ----
    int width = 1280, height = 720;
    parseFrameSize("render", args.get("size", "1280x720"), 16, true, width, height);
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
    // loadSpeech, but only the rendered part (plus half a second, past the resampler's filter,
    // so the jaw is the same) is resampled to the analysis rate: a short render of a long take
    // does not pay for converting all of it.
    SpeechAudio speech;
    speech.path = args.get("audio");
    speech.original = readAudio(speech.path);
    double duration = speech.original.duration();
    if (args.has("duration")) {
        const double d = args.number("duration", duration);
        if (d <= 0) throw UsageError("headmotion render: --duration must be positive");
        duration = std::min(duration, d);
    }
    {
        Signal part = speech.original;
        const std::size_t keep = std::size_t(std::ceil((duration + 0.5) * part.rate)) * std::size_t(std::max(1, part.channels));
        if (keep < part.samples.size()) part.samples.resize(keep);
        speech.analysis = resample(mixToMono(part), kAnalysisRate);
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

    // Level of detail from the head's size on screen: llvmpipe's rasteriser is the cost, so the
    // small heads of a grid use a simplified mesh and one large head keeps every triangle.
    const std::vector<Viewport> cells = gridLayout(int(clips.size()), width, height);
    const std::string lodArg = args.get("lod", "auto");
    double lod = 1.0;
    if (lodArg == "auto") {
        lod = lodRatioForHeight(headPixelHeight(full, frameHead(full.bounds, float(cells.front().width) / float(cells.front().height)),
                                                cells.front().height));
    } else {
        lod = args.number("lod", 1.0);
        if (lod <= 0.0 || lod > 1.0) throw UsageError("headmotion render: --lod is auto or a triangle ratio in (0, 1]");
    }
    // The teeth and gums inside the mouth: the head's ratio unless --lod-mouth says otherwise.
    // A third of it saves ~18% of the CPU of a 2x2 grid, but an open mouth then loses the
    // outline of the teeth (visible when zoomed), so it is an opt-in trade.
    double mouthLod = lod;
    if (args.has("lod-mouth")) {
        mouthLod = args.number("lod-mouth", 1.0);
        if (mouthLod <= 0.0 || mouthLod > 1.0) throw UsageError("headmotion render: --lod-mouth is a triangle ratio in (0, 1]");
    }
    const HeadModel model = lod < 0.999 || mouthLod < 0.999 ? simplifyHead(full, float(lod), float(mouthLod)) : full;
    auto onOff = [&](const char* name) {
        const std::string v = args.get(name, "on");
        if (v != "on" && v != "off") throw UsageError(std::string("headmotion render: --") + name + " is on or off");
        return v == "on";
    };
    const bool cull = onOff("cull");
    // Resolve only a box around each head (the rest of the cell is background).
    const bool boxes = onOff("boxes");

    // ---- render ----
    OsMesaContext context;
    HeadRenderer renderer(model, shaderDirectory());
    const long msaa = args.integer("msaa", 4);
    if (msaa < 0 || msaa > 16) throw UsageError("headmotion render: --msaa is 0..16 samples");
    OffscreenTarget target(width, height, int(msaa));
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
    char lodText[64];
    std::snprintf(lodText, sizeof lodText, " (LOD %.2f, mouth inside %.2f)", lod, mouthLod);
    progress("render: " + std::to_string(clips.size()) + " head(s), " + std::to_string(model.triangleCount()) + " triangles each" + lodText + ", " +
             std::to_string(frames) + " frames at " + std::to_string(fps) + " fps, " + glDescription());

    // Where the time goes, on this (the GL) thread: drawing includes waiting for llvmpipe's
    // rasteriser threads (glFinish), read-back is the resolve and glReadPixels, hand-off is the
    // wait for a free slot in the encoder's queue (the encoder runs on its own thread).
    double tRender = 0, tRead = 0, tCompose = 0, tHand = 0;
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    const auto start = Clock::now();
    std::vector<uint8_t> rgba;
    std::vector<HeadInstance> heads(clips.size());
    std::vector<Viewport> regions(clips.size());
    const int labelScale = std::max(2, std::min(4, cells.front().height / 110));
    for (long k = 0; k < frames; ++k) {
        const double t = double(k) / double(fps);
        for (std::size_t h = 0; h < clips.size(); ++h) {
            heads[h].viewport = cells[h];
            heads[h].camera = cameras[h];
            heads[h].pose.rotvec = clips[h].sample(t) * float(gain);
            heads[h].pose.jawOpen = jaw[k];
            heads[h].clear = false;
            heads[h].cullBackFaces = cull;
            regions[h] = boxes ? headScreenRect(model, cameras[h], heads[h].pose.rotvec, cells[h]) : cells[h];
        }
        const auto t0 = Clock::now();
        target.begin(heads.front().background);
        renderer.draw(heads, height);
        glFinish();
        const auto t1 = Clock::now();
        if (boxes) target.finish(rgba, regions);
        else target.finish(rgba);
        const auto t2 = Clock::now();
        drawSeparators(rgba, width, height, cells);
        for (std::size_t h = 0; h < clips.size(); ++h)
            drawLabel(rgba, width, height, cells[h].x + 4 * labelScale, cells[h].y + 4 * labelScale, clips[h].name, labelScale);
        const auto t3 = Clock::now();
        if (video) {
            video->addFrame(rgba);
        } else {
            char name[32];
            std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
            writePng(out + name, width, height, rgba);
        }
        const auto t4 = Clock::now();
        tRender += seconds(t0, t1);
        tRead += seconds(t1, t2);
        tCompose += seconds(t2, t3);
        tHand += seconds(t3, t4);
        if ((k + 1) % 50 == 0 || k + 1 == frames) {
            char buf[128];
            std::snprintf(buf, sizeof buf, "render: frame %ld/%ld, %.1f fps", k + 1, frames, double(k + 1) / seconds(start, Clock::now()));
            progress(buf);
        }
    }
    if (video) video->finish();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\n");
    {
        const double ms = 1e3 / double(frames);
        std::fprintf(stderr, "render: per frame %.2f ms drawing, %.2f ms resolve+read-back, %.2f ms labels, %.2f ms %s", tRender * ms,
                     tRead * ms, tCompose * ms, tHand * ms, video ? "waiting for the encoder" : "writing PNGs");
        if (video) {
            const VideoStats v = video->stats();
            std::fprintf(stderr, "; encoder thread %.2f ms RGBA->yuv420p, %.2f ms x264+AAC+mux", v.convertSeconds * ms, v.encodeSeconds * ms);
        }
        std::fprintf(stderr, "\n");
    }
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
                 {"lod-mouth", "RATIO", "triangle ratio of the teeth and gums (default: as --lod; lower is faster, the open mouth coarser)"},
                 {"cull", "on|off", "skip back faces (default on; off for a mesh whose inside shows)"},
                 {"boxes", "on|off", "resolve only a box around each head (default on)"},
                 {"out", "V.mp4|DIR", "the MP4 to write, or a folder for frame_NNNNN.png"},
             }},
            runRender};
}

}  // namespace headmotion::cli
