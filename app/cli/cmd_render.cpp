// headmotion render: the heads of several systems side by side, driven by their motion CSVs,
// with the jaw following the audio energy, to an H.264 MP4 with the audio muxed in (or a PNG
// sequence when --out is a folder). Headless: OSMesa, llvmpipe. The frames are ClipRenderer's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "clip_args.h"
#include "clip_renderer.h"
#include "commands.h"
#include "compose.h"
#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/systems.h"
#include "osmesa_context.h"
#include "renderer.h"

namespace headmotion::cli {
namespace {

namespace fs = std::filesystem;
using namespace headmotion::render;

glm::vec3 parsePivot(const std::string& s) {
    glm::vec3 p;
    if (std::sscanf(s.c_str(), "%f,%f,%f", &p.x, &p.y, &p.z) != 3 || !std::isfinite(p.x + p.y + p.z))
        throw UsageError("headmotion render: --pivot needs X,Y,Z in model units, got '" + s + "'");
    return p;
}

double ratio(const Args& args, const char* name, const char* what) {
    const double r = args.number(name, 1.0);
    if (r <= 0.0 || r > 1.0) throw UsageError(std::string("headmotion render: --") + name + " is " + what);
    return r;
}

bool onOff(const Args& args, const char* name) {
    const std::string v = args.get(name, "on");
    if (v != "on" && v != "off") throw UsageError(std::string("headmotion render: --") + name + " is on or off");
    return v == "on";
}

// The audio, with only the rendered part (plus half a second, past the resampler's filter, so
// the jaw is the same) resampled to the analysis rate: a short render of a long take does not
// pay for converting all of it. `duration` becomes the rendered length.
void analyseUpTo(SpeechAudio& speech, double until) {
    Signal part = speech.original;
    const std::size_t keep = std::size_t(std::ceil((until + 0.5) * part.rate)) * std::size_t(std::max(1, part.channels));
    if (keep < part.samples.size()) part.samples.resize(keep);
    speech.analysis = resample(mixToMono(part), kAnalysisRate);
}

// --duration, capped at `longest`.
double renderedDuration(const Args& args, double longest) {
    if (!args.has("duration")) return longest;
    const double d = args.number("duration", longest);
    if (d <= 0) throw UsageError("headmotion render: --duration must be positive");
    return std::min(longest, d);
}

SpeechAudio readRenderedSpeech(const Args& args, double& duration) {
    SpeechAudio speech;
    speech.path = args.get("audio");
    speech.original = readAudio(speech.path);
    duration = renderedDuration(args, speech.original.duration());
    analyseUpTo(speech, duration);
    return speech;
}

// NAME=FILE.csv, covering the whole rendered time (up to one video frame short at either end).
MotionClip readHeadMotion(const std::string& arg, double duration, int fps) {
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
        throw UsageError("headmotion render: --motion needs NAME=FILE.csv, got '" + arg + "'");
    MotionClip clip = readMotionClip(arg.substr(0, eq), arg.substr(eq + 1));
    char buf[160];
    if (clip.end() + 1.0 / double(fps) < duration - 1e-9) {
        std::snprintf(buf, sizeof buf, "motion ends at %.3f s, shorter than the audio (%.3f s)", clip.end(), duration);
        failInput(clip.path, "", buf);
    }
    if (clip.times.front() > 1.0 / double(fps) + 1e-9) {
        std::snprintf(buf, sizeof buf, "motion starts at %.3f s, after the audio starts (0 s)", clip.times.front());
        failInput(clip.path, atFrame(0), buf);
    }
    return clip;
}

// --experiment DIR [--split S] [--take K] [--systems a,b] [--start S] [--duration D]: the heads
// of one take of a split, read through the experiment folder model, with that take's own audio,
// over the split's stretch of it (times in the take, so no trimming of audio or CSVs is needed).
struct ExperimentClip {
    SpeechAudio speech;
    std::vector<MotionClip> heads;
    double t0 = 0, t1 = 0;
};

ExperimentClip readExperimentClip(const Args& args) {
    const ExperimentFolder f = openExperimentFolder(args.get("experiment"));
    const int split = splitIndex(args.get("split", "test"));
    if (!f.hasSplit(split)) failInput(f.paths.truth(split), "", std::string("the experiment has no ") + splitName(split) + " split");
    const std::vector<int> takes = f.takesIn(split);
    const int take = int(args.integer("take", takes.front()));
    if (std::find(takes.begin(), takes.end(), take) == takes.end())
        throw UsageError("headmotion render: --take " + std::to_string(take) + " is not in the " + splitName(split) + " split");
    std::vector<std::string> systems;
    for (std::string rest = args.get("systems", ""), item; !rest.empty();) {
        const std::size_t comma = rest.find(',');
        item = rest.substr(0, comma);
        rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
        if (!item.empty()) systems.push_back(item);
    }
    if (systems.empty()) {
        systems.push_back("groundtruth");
        for (const std::string& s : f.predictedSystems(split)) systems.push_back(s);
    }
    ExperimentClip c;
    for (const std::string& s : systems) {
        const MotionCsv m = rowsOfTake(isGroundTruthName(s) ? f.truth(split) : f.prediction(s, split), take);
        MotionClip clip;
        clip.name = isGroundTruthName(s) ? "ground truth" : systemShortLabel(s);
        clip.path = isGroundTruthName(s) ? f.paths.truth(split) : f.paths.prediction(s, split);
        clip.times = m.time;
        for (Eigen::Index i = 0; i < m.rows(); ++i) clip.rotvecs.push_back(glm::vec3(glm::dvec3(m.rotvec(0, i), m.rotvec(1, i), m.rotvec(2, i))));
        c.heads.push_back(std::move(clip));
    }
    const MotionClip& first = c.heads.front();
    c.t0 = first.times.front() + args.number("start", 0.0);
    c.t1 = c.t0 + renderedDuration(args, first.end() - c.t0);
    if (!(c.t0 < c.t1)) throw UsageError("headmotion render: --start " + args.get("start") + " is past the end of the take's stretch");
    c.speech.path = args.get("audio", f.takes[std::size_t(take)].audio);
    c.speech.original = readAudio(c.speech.path);
    analyseUpTo(c.speech, c.t1);
    return c;
}

int runRender(const Args& args) {
    // ---- options ----
    ClipSettings settings = videoSettings("render", args, "1280x720", 240);
    settings.gain = float(args.number("gain", 1.0));
    settings.cullBackFaces = onOff(args, "cull");
    settings.resolveBoxes = onOff(args, "boxes");  // resolve only a box around each head
    const std::string out = args.get("out");
    const std::vector<std::string> motionArgs = args.all("motion");
    const bool fromExperiment = args.has("experiment");
    if (fromExperiment == !motionArgs.empty())
        throw UsageError("headmotion render: give --experiment DIR, or --audio A and at least one --motion NAME=FILE.csv");
    if (!isVideoFile(out) && fs::path(out).has_extension() && !fs::is_directory(out))
        throw UsageError("headmotion render: --out must end in .mp4 or name a folder for PNG frames, got '" + out + "'");

    // ---- inputs (all checked before any output is made) ----
    SpeechAudio speech;
    Clip clip;
    if (fromExperiment) {
        ExperimentClip e = readExperimentClip(args);
        speech = std::move(e.speech);
        clip.heads = std::move(e.heads);
        clip.t0 = e.t0;
        clip.t1 = e.t1;
    } else {
        double duration = 0;
        speech = readRenderedSpeech(args, duration);
        clip.t1 = duration;
        for (const std::string& m : motionArgs) clip.heads.push_back(readHeadMotion(m, duration, settings.fps));
    }
    clip.audio = &speech.original;
    const std::string layout = args.get("layout", clip.heads.size() == 1 ? "single" : "grid");
    if (layout != "grid" && layout != "single") throw UsageError("headmotion render: --layout is grid or single");
    if (layout == "single" && clip.heads.size() != 1) throw UsageError("headmotion render: --layout single takes exactly one head");
    LoadOptions load;
    if (args.has("pivot")) {
        load.hasPivot = true;
        load.pivot = parsePivot(args.get("pivot"));
    }
    const HeadModel full = loadHead(args, load);

    // Level of detail from the head's size on screen: llvmpipe's rasteriser is the cost, so the
    // small heads of a grid use a simplified mesh and one large head keeps every triangle.
    const double lod = args.get("lod", "auto") == "auto"
                           ? gridLodRatio(full, int(clip.heads.size()), settings.width, settings.height)
                           : ratio(args, "lod", "auto or a triangle ratio in (0, 1]");
    // The teeth and gums inside the mouth: the head's ratio unless --lod-mouth says otherwise.
    // A third of it saves ~18% of the CPU of a 2x2 grid, but an open mouth then loses the
    // outline of the teeth (visible when zoomed), so it is an opt-in trade.
    const double mouthLod = args.has("lod-mouth") ? ratio(args, "lod-mouth", "a triangle ratio in (0, 1]") : lod;
    const std::vector<float> jaw = jawFromAudio(speech.analysis, double(settings.fps), clipFrames(0.0, clip.t1, settings.fps));
    clip.jaw = &jaw;

    // ---- render ----
    OsMesaContext context;
    ClipRenderer renderer(lod < 0.999 || mouthLod < 0.999 ? simplifyHead(full, float(lod), float(mouthLod)) : full, settings);
    const long frames = clipFrames(clip.t0, clip.t1, settings.fps);
    char line[160];
    std::snprintf(line, sizeof line, "render: %zu head(s), %zu triangles each (LOD %.2f, mouth inside %.2f), %ld frames at %d fps, ",
                  clip.heads.size(), renderer.model().triangleCount(), lod, mouthLod, frames, settings.fps);
    progress(line + glDescription());
    const ClipStats s = renderer.render(clip, out, [](const ClipProgress& p) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "render: frame %ld/%ld, %.1f fps", p.frame, p.frames, double(p.frame) / p.seconds);
        progress(buf);
    });

    // Where the time went, on the GL thread and (for an MP4) on the encoder's.
    const double ms = 1e3 / double(s.frames);
    std::fprintf(stderr, "\nrender: per frame %.2f ms drawing, %.2f ms resolve+read-back, %.2f ms labels, %.2f ms %s", s.drawSeconds * ms,
                 s.readSeconds * ms, s.labelSeconds * ms, s.writeSeconds * ms, s.video ? "waiting for the encoder" : "writing PNGs");
    if (s.video)
        std::fprintf(stderr, "; encoder thread %.2f ms RGBA->yuv420p, %.2f ms x264+AAC+mux", s.encoder.convertSeconds * ms, s.encoder.encodeSeconds * ms);
    std::fprintf(stderr, "\n");
    const double videoSeconds = double(s.frames) / double(settings.fps);
    std::printf("%s: %ld frames, %.2f s of video in %.2f s (%.2fx real time)\n", out.c_str(), s.frames, videoSeconds, s.seconds, videoSeconds / s.seconds);
    return 0;
}

}  // namespace

Command renderCommand() {
    return {{"render",
             "render heads driven by motion CSVs to an H.264 MP4 with the audio (or PNG frames), headless",
             joinOptions(
                 headOptions(),
                 std::vector<OptionSpec>{
                     {"experiment", "DIR", "render one take of an experiment's split: its ground truth and predictions with the take's own audio"},
                     {"split", "S", "with --experiment: train | valid | test (default test)"},
                     {"take", "K", "with --experiment: the take (default the split's first)"},
                     {"systems", "LIST", "with --experiment: groundtruth,mfcc,cccae_pf,... (default the ground truth and every system)"},
                     {"start", "S", "with --experiment: seconds after the split's stretch of the take begins (default 0)"},
                     {"audio", "A.wav", "the take's audio: muxed into the video, and the jaw follows its energy"},
                     {"motion", "NAME=R.csv", "a system's head motion (time,rx,ry,rz at 100 Hz), labelled NAME; repeat for more heads", true},
                     {"layout", "grid|single", "heads side by side (default for several) or one head filling the frame"},
                 },
                 videoOptions("1280x720"),
                 std::vector<OptionSpec>{
                     {"gain", "G", "multiply every rotation angle by G (default 1)"},
                     {"duration", "S", "render only S seconds"},
                     {"pivot", "X,Y,Z", "rotation centre for a mesh without a head node, in model units"},
                     {"lod", "auto|RATIO", "triangle ratio of the simplified mesh (auto: full for one head, fewer for a grid)"},
                     {"lod-mouth", "RATIO", "triangle ratio of the teeth and gums (default: as --lod; lower is faster, the open mouth coarser)"},
                     {"cull", "on|off", "skip back faces (default on; off for a mesh whose inside shows)"},
                     {"boxes", "on|off", "resolve only a box around each head (default on)"},
                     {"out", "V.mp4|DIR", "the MP4 to write, or a folder for frame_NNNNN.png"},
                 })},
            runRender};
}

}  // namespace headmotion::cli
