// The command line of headmotion-gui.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "anti_aliasing.h"
#include "headmotion/external_system.h"
#include "headmotion/metrics.h"
#include "headmotion/motion_strength.h"

namespace headmotion::gui {

struct Options {
    std::string experiment, audio, head, screenshot;
    std::string clockLog;       // CSV per frame: when the playhead was read and swapped in (monotonic us), playhead
    std::vector<std::pair<std::string, std::string>> motions;  // name, file
    std::vector<ExternalSystem> systems;  // --system NAME=P: other models on the experiment's frames
    long frames = 0;            // > 0: run this many frames, then exit (with --screenshot: save it)
    int width = 1600, height = 900;
    double lod = -1;            // < 0: chosen from the number of heads
    render::AntiAliasing antiAliasing = render::AntiAliasing::kAuto;  // the heads' (--aa)
    std::string jawMorph;       // the morph target that opens the mouth; empty: found by name
    bool blink = true;          // seeded eye blinks (render/blinks.h)
    MotionStrength strength;    // --gain, --smooth: the sliders' values at start
    bool play = false;
    std::string takeAudio, takeMotion;  // --take A.wav:M.bvh: run the experiment on it at start
    std::string out = "headmotion-experiment", split = "time:0.7,0.15,0.15", config;
    bool outGiven = false;  // --out named: the --take run writes there even if it exists
    bool quick = false;
    double alpha = -1;          // >= 0: retrain the CCCAE for this alpha once the models are loaded
    bool wait = false;          // with --frames: count frames only once the experiment/retraining finished
    double seconds = 0;         // > 0: run this long (wall time) like --frames, then exit
    double benchmark = 0;       // > 0: loop playback this many seconds, print frames/s and memory, exit
    int threads = 1;            // retraining threads (a core stays with the window)
    std::optional<LocalCcaFit> localCcaFit;  // --local-cca-fit: score with it, not the experiment's
    // Live mode (live_session.h): the experiment's models driven by a microphone or a file.
    bool live = false;          // --live: start with the microphone on
    std::string liveFrom;       // --live-from A.wav: the file through the same path, in real time
    bool livePlay = false;      // --live-play: and heard on the default output
    std::string inputDevice;    // --input-device NAME: the microphone (default: the default input)
    std::string record;         // --record DIR: the live take saved there when it stops
    bool livePostfilter = false;  // --live-postfilter: the post-filtered heads too
    int lookahead = -1;         // --lookahead L: future frames (< 0: the paper's 25; less is not the paper's model)
};

// Parsed by the CLI's option parser (app/args/args.h), so a malformed option is a UsageError with
// one line naming it, exit 1, as in every headmotion command; `help` set for --help.
Options parseOptions(int argc, char** argv, bool& help);
std::string usage();  // the --help text

}  // namespace headmotion::gui
