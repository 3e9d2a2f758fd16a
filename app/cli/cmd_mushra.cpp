// headmotion mushra: the MUSHRA stimuli of a finished experiment (paper 3.4): test groups of
// seeded test-set segments, each rendered headless with one head per video for the hidden
// reference, every system and the anchor, all with the segment's own audio; names carry only
// hidden ids (manifest.csv maps them, manifest.json holds the notes), plus the participants' page
// (index.html) and, given the videos' URLs, HEMVIP's configs (hemvip/<participant>_g<group>.json).
// Each MP4 appears under its name only when complete (VideoWriter: temporary name, rename), so
// a re-run renders only the missing ones. The frames are ClipRenderer's.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "clip_args.h"
#include "clip_renderer.h"
#include "commands.h"
#include "compose.h"
#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion::cli {
namespace {

namespace fs = std::filesystem;
using namespace headmotion::render;

struct TakeAudio {
    SpeechAudio speech;
    std::vector<float> jaw;  // per video frame of the whole take, so every segment opens it alike
};

// The stimulus's motion on the take's timeline (stimulusMotion counts from the segment start).
MotionClip stimulusClip(const mushra::Stimulus& s, const MotionTrack& track) {
    MotionTrack m = mushra::stimulusMotion(s, track);
    for (double& t : m.time) t += s.segment.start;
    return motionClip(s.id, s.motionFile, m);
}

// HEMVIP plays every stimulus from a URL, so its configs are written only when the URLs are known.
void reportHemvip(const std::string& out, const mushra::Design& design, const mushra::VideoUrls& urls, bool fromBase) {
    if (urls.empty()) {
        mushra::removeHemvipConfigs(out);  // an earlier run's would name videos no longer there
        std::printf("%s: no HEMVIP configs (give --video-base-url or --video-urls once the videos are uploaded; docs/mushra.md)\n", out.c_str());
        return;
    }
    mushra::writeHemvipConfigs(out, design, urls);
    const int n = mushra::participantCount(design.options);
    std::printf("%s/hemvip/: %d HEMVIP configs, one per participant, each with its own order of trials and videos (manifest.json); "
                "copy them all to HEMVIP's configs/<test_id>/ (%s/hemvip/README.md)\n", out.c_str(), n, out.c_str());
    if (fromBase && urls.begin()->second.find("vimeo.com") == std::string::npos)
        std::printf("note: HEMVIP's master branch plays stimuli through the Vimeo player; plain MP4 URLs need a HEMVIP with an HTML5 "
                    "<video> player, or give the Vimeo URLs with --video-urls (docs/mushra.md)\n");
}

int runMushra(const Args& args) {
    // ---- options ----
    mushra::DesignOptions o;
    o.groups = int(args.integer("groups", 5, 1, 1000));
    o.samples = int(args.integer("samples", 3, 1, 1000));
    o.minSeconds = args.number("min", 8.0);
    o.maxSeconds = args.number("max", 12.0);
    o.anchor = args.word("anchor", "shifted", {"shifted", "other-take"});
    o.participants = int(args.integer("participants", 4 * o.groups, 1, 100000));
    const long seed = args.integer("seed", 1);
    if (seed < 0) args.fail("--seed must be >= 0, got '" + args.get("seed") + "'");
    const double lod = args.number("lod", 1.0);
    if (!(lod > 0.0 && lod <= 1.0)) args.fail("--lod is a triangle ratio in (0, 1], got '" + args.get("lod") + "'");
    o.seed = std::uint64_t(seed);
    ClipSettings settings = videoSettings(args, "960x720", 120);
    const GlChoice glAsked = glChoice(args);
    settings.labels = false;  // a label would give the condition away
    settings.progressEvery = 25;
    const int fps = settings.fps;
    o.frameStep = 1.0 / double(fps);
    if (args.has("systems")) o.systems = splitList(args.get("systems"));  // else the library's default
    for (const std::string& a : args.all("audio")) {
        const std::size_t eq = a.find('=');
        char* end = nullptr;
        const long take = eq == std::string::npos ? -1 : std::strtol(a.c_str(), &end, 10);
        if (eq == std::string::npos || end != a.c_str() + eq || take < 0 || eq + 1 == a.size())
            args.fail("--audio needs TAKE=FILE (take index as in the experiment), got '" + a + "'");
        o.audioOverride[int(take)] = a.substr(eq + 1);
    }
    const std::string out = args.get("out");
    const std::string experiment = args.get("experiment");

    if (args.has("video-base-url") && args.has("video-urls"))
        args.fail("give --video-base-url or --video-urls, not both");

    // ---- the design and every input, before any output ----
    const mushra::ExperimentInfo ex = mushra::readExperiment(experiment, o.audioOverride);
    mushra::Design design = mushra::planDesign(ex, o);
    const mushra::VideoUrls urls = args.has("video-base-url") ? mushra::videoUrlsFromBase(design, args.get("video-base-url"))
                                   : args.has("video-urls")   ? mushra::readVideoUrls(args.get("video-urls"), design)
                                                              : mushra::VideoUrls{};
    for (const std::string& w : design.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::map<std::string, MotionTrack> tracks;  // condition -> its motion
    tracks["reference"] = ex.testTruth;
    tracks["anchor"] = mushra::mergeTracks(ex.allTruth);
    for (const std::string& s : o.systems) tracks[s] = ex.prediction(s);
    std::vector<MotionClip> motions;
    for (const mushra::Stimulus& s : design.stimuli) motions.push_back(stimulusClip(s, tracks.at(s.condition)));
    std::map<int, TakeAudio> audio;
    for (const mushra::Stimulus& s : design.stimuli) {
        if (audio.count(s.segment.take)) continue;
        TakeAudio& a = audio[s.segment.take];
        a.speech = loadSpeech(s.audioFile);
        if (a.speech.original.duration() + 0.05 < s.segment.end) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "audio lasts %.2f s, the segment ends at %.2f s (is this the experiment's take %d?)",
                          a.speech.original.duration(), s.segment.end, s.segment.take);
            failInput(s.audioFile, "", buf);
        }
        a.jaw = jawFromAudio(a.speech.analysis, double(fps), long(std::ceil(a.speech.original.duration() * double(fps))) + 2);
    }
    // The GL context first: manifest.json records how the videos are drawn.
    HeadlessGl context(glAsked);
    HeadModel model = loadHead(args);
    if (lod < 1.0) model = simplifyHead(model, float(lod));
    ClipRenderer renderer(std::move(model), settings);
    std::fprintf(stderr, "mushra: GL: %s, %s\n", context.description().c_str(), renderer.antiAliasingLine().c_str());
    design.rendering = {{"anti_aliasing", antiAliasingLabel(renderer.settings().aa, renderer.settings().msaa)}, {"gl", glChoiceName(context.path())}, {"gl_renderer", glDescription()}};

    // ---- manifest and page ----
    ensureDirectory(out);
    ensureDirectory(out + "/videos");
    mushra::writeManifest(out + "/manifest.csv", design);
    mushra::writeTestPage(out, design);
    reportHemvip(out, design, urls, args.has("video-base-url"));
    // Leftovers of a killed run (VideoWriter's temporary names) go; finished videos stay.
    for (const auto& e : fs::directory_iterator(out + "/videos"))
        if (e.path().filename().string().find(".mp4.tmp-") != std::string::npos) fs::remove(e.path());

    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < design.stimuli.size(); ++i)
        if (!fs::exists(out + "/" + design.stimuli[i].file)) todo.push_back(i);
    std::printf("%s: %zu stimuli (%d group(s) x %d segment(s) x %zu conditions), %zu already rendered, %zu to render\n", out.c_str(),
                design.stimuli.size(), o.groups, o.samples, design.conditions.size(), design.stimuli.size() - todo.size(), todo.size());
    if (todo.empty()) return 0;

    // ---- render ----
    const auto start = std::chrono::steady_clock::now();
    auto secondsSinceStart = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    long framesDone = 0, framesTotal = 0;
    for (std::size_t i : todo) framesTotal += clipFrames(design.stimuli[i].segment.start, design.stimuli[i].segment.end, fps);
    for (std::size_t n = 0; n < todo.size(); ++n) {
        const mushra::Stimulus& s = design.stimuli[todo[n]];
        const TakeAudio& take = audio.at(s.segment.take);
        Clip clip;
        clip.heads = {motions[todo[n]]};
        clip.audio = &take.speech.original;  // the same samples for every condition of the segment
        clip.jaw = &take.jaw;
        clip.t0 = s.segment.start;
        clip.t1 = s.segment.end;
        const ClipStats rendered = renderer.render(clip, out + "/" + s.file, [&](const ClipProgress& p) {
            const double secs = secondsSinceStart();
            const long done = framesDone + p.frame;
            char buf[200];
            std::snprintf(buf, sizeof buf, "mushra: video %zu/%zu (%s %s), frame %ld/%ld, %.1f fps, about %.0f s left", n + 1, todo.size(),
                          s.trialId.c_str(), s.condition.c_str(), p.frame, p.frames, double(done) / secs,
                          double(framesTotal - done) * secs / double(done));
            progress(buf);
        });
        framesDone += rendered.frames;
    }
    std::fprintf(stderr, "\n");
    std::printf("%s: rendered %zu video(s), %ld frames in %.1f s; open %s/index.html\n", out.c_str(), todo.size(), framesDone,
                secondsSinceStart(), out.c_str());
    return 0;
}

}  // namespace

Command mushraCommand() {
    return {{"mushra",
             "MUSHRA stimuli of an experiment: hidden-id MP4s (reference, systems, anchor), manifest.csv, index.html test page",
             joinOptions(
                 std::vector<OptionSpec>{
                     {"experiment", "DIR", "a finished `headmotion experiment --out DIR`"},
                     {"groups", "N", "test groups, 1 to 1000 (default 5; each participant takes one)"},
                     {"participants", "N", "HEMVIP configs, one per participant, taking the groups in turn, each in its own seeded order "
                                           "(default 4 per group)"},
                     {"samples", "N", "test-set segments per group, 1 to 1000 (default 3)"},
                     {"min", "S", "shortest segment in seconds (default 8)"},
                     {"max", "S", "longest segment in seconds (default 12)"},
                     {"anchor", "shifted|other-take", "anchor motion: the same take's ground truth elsewhere (default), or another test take's"},
                     {"systems", "LIST",
                      "systems to show, comma separated (default " + joinList(mushra::DesignOptions{}.systems) +
                          ", the paper's post-filtered systems; the raw regressions: " + systemIdList(false) + ")"},
                     {"seed", "S", "random seed (default 1); the same seed gives the same stimuli and ids"},
                     {"audio", "TAKE=FILE", "the audio of take TAKE when the experiment folder does not record it (repeatable)", true},
                     {"video-base-url", "URL", "HEMVIP configs: the videos uploaded under their names to URL (URL/<id>.mp4)"},
                     {"video-urls", "MAP.csv", "HEMVIP configs: each video's URL from a CSV with the columns id,url (e.g. Vimeo links)"},
                 },
                 videoOptions("960x720"), headOptions(),
                 std::vector<OptionSpec>{
                     {"lod", "RATIO", "triangle ratio of a simplified head (default 1: every triangle)"},
                     {"out", "STIM", "output folder: videos/, manifest.csv, manifest.json, index.html, hemvip/g<N>.json"},
                 })},
            runMushra};
}

}  // namespace headmotion::cli
