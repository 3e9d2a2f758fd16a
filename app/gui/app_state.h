// Everything the GUI's panels read and change, in one place (owned by main, passed by reference).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "anti_aliasing.h"
#include "experiment_job.h"
#include "playback.h"
#include "alpha_sweep_job.h"
#include "live_session.h"
#include "session.h"

namespace headmotion::gui {

// The heads' shared view, each head framed by render::frameHead from its headBounds.
struct OrbitCamera {
    float yaw = 0.0f, pitch = 0.0f, zoom = 1.0f;  // radians, radians, > 1 closer
    glm::vec2 pan{0.0f};                          // the picture's shift in cell heights (x right, y up)
    void reset() { *this = OrbitCamera{}; }       // "frame head": the head framed from the front
    // A drag under way: its button (-1: none), where the button went down (ImGui units), and the
    // view then. The view follows the pointer's offset from that point, so a pointer that
    // jumped before the press does not turn it.
    struct Drag {
        int button = -1;
        bool pan = false;
        glm::vec2 from{0.0f};
        float yaw = 0.0f, pitch = 0.0f;
        glm::vec2 pan0{0.0f};
    } drag;
};

// The take box and the experiment run from the window.
struct TakeInputs {
    std::string audio, motion, outDir = "headmotion-experiment", split = "time:0.7,0.15,0.15";
    bool quick = false;
    std::string configPath;  // --config, "" for the defaults
    bool replace = false;    // the user confirmed writing into outDir although it exists
    // The folder the next run writes: outDir, or while it exists and replace is off the first
    // free "<outDir>-2", "<outDir>-3", ...: a run from the window never replaces one silently.
    std::string target() const;
};

// The alpha slider snaps to these; any other alpha in [0, 100] can be typed.
inline constexpr float kAlphaStops[] = {0.0f, 0.25f, 0.5f, 1.0f, 2.0f, 4.0f};

struct AlphaControl {
    float alpha = 1.0f;
    float requested = -1.0f;  // the last alpha sent to the worker
    float shown = -1.0f;      // the alpha whose finished result the heads show (the experiment's at first)
};

// The live mode's controls (the "microphone" toggle and its settings).
struct LiveControl {
    bool on = false;              // the toggle: a LiveSession runs
    std::string from;             // a file in real time instead of the microphone (--live-from)
    bool play = false;            // ... heard on the default output (--live-play)
    std::string device;           // the microphone's name ("": the default input)
    std::string record;           // the take is saved here when the session stops ("": not saved)
    bool postfilter = false;      // the post-filtered heads too
    int lookahead = 25;           // future frames; under the regression's 25 it is NOT the paper's model
    std::string problem;          // why the last start failed (the device problem), one line
    bool saved = false;           // the running session's take is saved
};

struct AppState {
    Session session;
    std::unique_ptr<PlaybackClock> clock = std::make_unique<SilentClock>(0, 0);
    ClockNotice clockNotice;          // what plays the take; printed on the terminal when it changes
    OrbitCamera camera;
    float gain = 1.0f;
    float smooth = 0.0f;  // seconds of the heads' smoothing (SystemTrack::played), display only
    std::vector<std::string> errors;    // shown in red on the status line, newest last
    std::vector<std::string> warnings;  // shown in yellow: the session's and the last run's
    std::string notice;                 // what the last action did, when no error or warning shows
    std::vector<std::string> headFeatures;  // the head's jaw and blinks, e.g. "jaw: none (...)"
    std::string runningInto;            // the folder the running (or last) experiment writes
    std::string folderBox;            // the "open experiment" path box
    std::string audioOption;          // --audio, used when the folder names no audio
    std::optional<LocalCcaFit> localCcaFit;  // --local-cca-fit: instead of the experiment's definition
    std::vector<ExternalSystem> externalSystems;  // --system: shown with every split and take
    TakeInputs take;
    ExperimentJob experiment;
    std::unique_ptr<AlphaSweepJob> alphaSweep;
    AlphaControl alpha;
    LiveControl liveControl;
    std::unique_ptr<LiveSession> live;  // while the toggle is on; `session` then holds its heads
    Session offline;                    // the session live mode put aside, back when it stops
    int alphaSweepThreads = 1;
    bool autoplay = false;            // a new session starts playing (--play, --frames, --benchmark)
    render::AntiAliasing antiAliasing = render::AntiAliasing::kAuto;  // the heads' (--aa; HeadsTarget resolves auto)
    std::string antiAliasingLine;     // what it resolved to (HeadsTarget::antiAliasingLine), under the head's features
    double loopFrom = 0, loopTo = 0;  // the timeline's selection (seconds); empty when equal
    bool loop = false;                // loop the selection
    bool selecting = false;           // a drag on the timeline is under way
    bool showHelp = false;            // the help overlay (F1, ?, H)
    struct Layout {
        float headsShare = 0.58f;     // of the window's height, above the panel (its top edge drags)
        float controlsWidth = 0;      // the panel's left column, window units (0: its default)
    } layout;

    // Replaces the session (the old one stays on error, which goes to `errors`) and starts the
    // alpha worker on the folder's models.
    void openExperiment(const std::string& dir);
    // Shows another split or take of the open experiment (its own audio, jaw, mask, metrics).
    void showSplit(int split, int take);
    // Starts the experiment on take.audio + take.motion (errors go to `errors`); clears the
    // earlier messages.
    void runExperiment();
    // Files or folders dropped on the window together. An audio file and a BVH (or a folder
    // holding exactly one of each) start the experiment on them; one of the two fills its field
    // and `notice` says what is missing; an experiment folder opens; a motion CSV is one more
    // head; anything else is an error naming the file.
    void dropped(const std::vector<std::string>& paths);
    // Per frame: a finished experiment is opened, new alpha predictions go into the session.
    void update();
    // Sends alpha.alpha to the worker. Until its result (or a training snapshot of it) comes, the
    // heads it changes show "alpha A: retraining" instead of numbers that are not alpha A's.
    void requestAlpha();
    // Stops the retrain and shows the last finished alpha again.
    void cancelAlpha();
    // The toggle: a LiveSession on the open experiment's models from the microphone (or the
    // file), the offline session put aside; a device or model problem goes to `errors` (and
    // stderr) and to liveControl.problem, and the viewer stays offline. stopLive saves the take
    // into liveControl.record when set, prints the session's numbers on stdout and brings the
    // offline session back.
    void startLive();
    void stopLive();
    // Saves the running live take into `dir` (errors go to `errors`).
    void saveLive(const std::string& dir);
    void resetClock();
    void applyLoop();
    void report(const std::string& message);
};

}  // namespace headmotion::gui
