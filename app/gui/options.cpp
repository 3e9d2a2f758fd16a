#include "options.h"

#include <algorithm>
#include <string>
#include <tuple>

#include "args.h"
#include "key_events.h"

namespace headmotion::gui {
namespace {

const cli::CommandSpec& spec() {
    static const cli::CommandSpec s{
        "headmotion-gui",
        "The viewer: heads driven by an experiment's ground truth and predictions, or by motion CSVs, with the audio.",
        {{"experiment", "DIR", "a finished `headmotion experiment` folder: ground truth and every prediction of the test split"},
         {"audio", "A.wav", "the take's audio when DIR/config.json names none (the jaw follows its energy)"},
         {"motion", "NAME=FILE", "one more head: our CSV (time,rx,ry,rz) or any file `motion` reads; the first track is the reference", true},
         {"system", "NAME=P", "with --experiment: another model's motion, scored like the folder's systems (a file per take, a folder\n"
                              "by stem, or the split's CSV; external_system.h)", true},
         {"head", "H.glb", "the head (default: the ICT head from the assets, else the fallback head)"},
         {"lod", "R", "triangle ratio of the head mesh in (0, 1] (default: chosen for the number of heads)"},
         {"jaw-morph", "NAME", "the morph target that opens the mouth (default: jawOpen, mouthOpen, viseme_aa or MouthOpen)"},
         {"blink", "on|off", "seeded eye blinks, the same in every head and in `render` and `mushra` (default on)"},
         {"gain", "G", "the heads' motion gain at start (the panel's slider; default 1)"},
         {"smooth", "S", "the heads' smoothing at start, Gaussian FWHM in seconds (the panel's slider; default 0; the picture only)"},
         {"aa", "auto|fxaa|msaa4|none", "the heads' anti-aliasing (default auto: FXAA on a software GL such as llvmpipe, 4x\n"
                                        "multisampling on a GPU), as in `render` and `mushra`"},
         {"size", "WxH", "window size in pixels, 64 to 8192 each (default 1600x900)"},
         {"play", "", "start playing"},
         {"frames", "N", "run N frames (1 to 10000000) and exit 0; with --screenshot, save the last one as PNG"},
         {"screenshot", "P.png", "with --frames or --seconds: the last frame's PNG"},
         {"seconds", "S", "like --frames, but run S seconds of wall time, up to 86400 (playback plays S seconds)"},
         {"wait", "", "with --frames/--seconds: start counting once the experiment and any retraining are done"},
         {"take", "A.wav:M.bvh", "run the experiment on this take in the background (into --out), then show it"},
         {"out", "DIR", "with --take: the experiment's folder (default ./headmotion-experiment)"},
         {"split", "S", "with --take: as `headmotion experiment --split` (default time:0.7,0.15,0.15)"},
         {"quick", "", "with --take: few epochs"},
         {"config", "C.json", "with --take: the experiment's parameters"},
         {"alpha", "A", "retrain the CCCAE and its regressor for alpha A in [0, 100] once loaded (from the pre-trained\n"
                        "autoencoder, the experiment's epochs; saved in DIR/alpha/A)"},
         {"threads", "N", "threads for retraining, 1 to 256 (default 1: the other core draws the window)"},
         cli::localCcaFitOption(),
         {"live", "", "live mode: the experiment's (--experiment DIR) models driving M_MFCC and M_CCCAE from the microphone"},
         {"live-from", "A.wav", "live mode fed this file in real time, blocks as a device delivers them"},
         {"live-play", "", "with --live-from: also play the file on the default output (it then paces the blocks)"},
         {"input-device", "NAME", "the microphone (here and for the window's microphone toggle): the first input device whose name contains NAME (default: the default input)"},
         {"record", "DIR", "save the live take into DIR when it stops: audio.wav, <system>.csv (as predict writes), frames.csv"},
         {"live-postfilter", "", "live mode also shows the post-filtered heads (49 frames later)"},
         {"lookahead", "L", "live mode's future frames, 0 to 25 (default 25, the paper's model; less is NOT the paper's model)"},
         {"benchmark", "S", "loop playback for S seconds (up to 86400); print frames/s and resident memory every minute"},
         {"clock-log", "P.csv", "at exit, per frame: when the playhead was read and when the frame was swapped in\n"
                                "(monotonic clock, us) and the playhead (s), for bench/av_sync.sh"}}};
    return s;
}

// NAME<sep>VALUE with both sides non-empty, else a UsageError naming the option.
std::pair<std::string, std::string> pairOf(const cli::Args& args, const std::string& name, char sep, const std::string& form,
                                           const std::string& text) {
    const std::size_t at = text.find(sep);
    if (at == std::string::npos || at == 0 || at + 1 == text.size())
        args.fail("--" + name + " needs " + form + ", got '" + text + "'");
    return {text.substr(0, at), text.substr(at + 1)};
}

// A positive amount up to `hi`; absent: `fallback`.
double positive(const cli::Args& args, const std::string& name, double fallback, double hi, const std::string& what) {
    const double v = args.number(name, fallback);
    if (args.has(name) && !(v > 0 && v <= hi)) args.fail("--" + name + " needs " + what + ", more than 0 and at most " + std::to_string(long(hi)));
    return v;
}

}  // namespace

std::string usage() {
    std::string text = cli::usageText(spec()) + "\nin the window:\n";
    for (const InputHelp& h : inputHelp()) {
        std::string input = h.input;
        input.resize(std::max<std::size_t>(input.size(), 36), ' ');
        text += "  " + input + h.action + "\n";
    }
    return text;
}

Options parseOptions(int argc, char** argv, bool& help) {
    const cli::Args args(spec(), std::vector<std::string>(argv + 1, argv + argc));
    help = args.help();
    Options o;
    if (help) return o;
    o.experiment = args.get("experiment", "");
    o.audio = args.get("audio", "");
    o.head = args.get("head", "");
    o.screenshot = args.get("screenshot", "");
    o.clockLog = args.get("clock-log", "");
    o.play = args.has("play");
    o.quick = args.has("quick");
    o.wait = args.has("wait");
    o.out = args.get("out", o.out);
    o.outGiven = args.has("out");
    o.split = args.get("split", o.split);
    o.config = args.get("config", "");
    if (args.has("take")) std::tie(o.takeAudio, o.takeMotion) = pairOf(args, "take", ':', "AUDIO:MOTION, e.g. a.wav:a.bvh", args.get("take"));
    for (const std::string& m : args.all("motion")) o.motions.push_back(pairOf(args, "motion", '=', "NAME=FILE.csv", m));
    for (const std::string& m : args.all("system")) o.systems.push_back(parseExternalSystem(m));
    if (!o.systems.empty() && o.experiment.empty()) args.fail("--system goes with --experiment; give other motion with --motion NAME=FILE");
    if (args.has("alpha")) o.alpha = args.number("alpha", 1, 0, 100);
    o.threads = int(args.integer("threads", 1, 1, 256));
    o.localCcaFit = cli::localCcaFit(args);
    o.seconds = positive(args, "seconds", 0, 86400, "a duration");
    o.benchmark = positive(args, "benchmark", 0, 86400, "seconds");
    o.live = args.has("live");
    o.liveFrom = args.get("live-from", "");
    o.livePlay = args.has("live-play");
    o.inputDevice = args.get("input-device", "");
    o.record = args.get("record", "");
    o.livePostfilter = args.has("live-postfilter");
    if (args.has("lookahead")) o.lookahead = int(args.integer("lookahead", 25, 0, 25));
    if (o.live && !o.liveFrom.empty()) args.fail("--live and --live-from contradict each other: the microphone or a file");
    if (o.livePlay && o.liveFrom.empty()) args.fail("--live-play goes with --live-from");
    o.jawMorph = args.get("jaw-morph", "");
    o.blink = args.word("blink", "on", {"on", "off"}) == "on";
    o.strength = cli::motionStrength(args);
    render::parseAntiAliasing(args.word("aa", "auto", render::antiAliasingNames()), o.antiAliasing);
    if (args.has("lod")) {
        o.lod = args.number("lod", 1);
        if (!(o.lod > 0 && o.lod <= 1)) args.fail("--lod is a triangle ratio in (0, 1], got '" + args.get("lod") + "'");
    }
    o.frames = args.integer("frames", 0);
    if (args.has("frames") && (o.frames < 1 || o.frames > 10000000)) args.fail("--frames needs a whole number from 1 to 10000000, got '" + args.get("frames") + "'");
    cli::parseFrameSize(args, "1600x900", 64, false, o.width, o.height);
    if (!o.screenshot.empty() && o.frames == 0 && o.seconds == 0) args.fail("--screenshot needs --frames N or --seconds S");
    return o;
}

}  // namespace headmotion::gui
