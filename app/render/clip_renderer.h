// Rendering a clip: the one frame loop behind `headmotion render` and `headmotion mushra`. At
// each video frame's time the heads take their pose from their motion and the jaw its opening
// from the audio; they are drawn side by side (gridLayout), read back, labelled and written as
// an H.264 MP4 with that stretch of the audio muxed in (VideoWriter: temporary name, renamed
// when complete), or as frame_NNNNN.png in a folder. Needs a current GL 3.3 core context (the
// headless HeadlessGl, or a window's); no GL library is linked here.
//
//   HeadlessGl gl;
//   ClipRenderer clips(model, {.width = 1280, .height = 720, .fps = 25});
//   const auto jaw = jawFromAudio(speech.analysis, 25, clipFrames(0, 10, 25));
//   Clip clip{.heads = {gt, cccae}, .audio = &speech.original, .jaw = &jaw, .t0 = 0, .t1 = 10};
//   ClipStats s = clips.render(clip, "out.mp4", [](const ClipProgress& p) { ... });
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "anti_aliasing.h"
#include "assets.h"
#include "blinks.h"
#include "head_model.h"
#include "headmotion/audio.h"
#include "video_writer.h"

namespace headmotion::render {

struct ClipSettings {
    int width = 1280, height = 720;    // pixels; even for an MP4 (yuv420p)
    int fps = 25;
    // auto: resolved when the renderer is made, from the GL_RENDERER string (anti_aliasing.h).
    AntiAliasing aa = AntiAliasing::kAuto;
    int msaa = 4;                      // multisampling samples under kMsaa
    std::string preset = "superfast";  // x264 preset of an MP4
    float gain = 1.0f;                 // every rotation angle is multiplied by it
    bool labels = true;                // each head's name in its cell's top-left corner
    bool cullBackFaces = true;         // as HeadInstance::cullBackFaces
    // Resolve, read back and encode only a box around each head (headScreenRect): the same
    // frames (tests/render/test_clip_renderer), a third less CPU outside llvmpipe.
    bool resolveBoxes = true;
    long progressEvery = 50;           // frames between progress calls (the last frame calls too)
    BlinkOptions blinks;               // on the take's time axis: the same in every clip of a take
};

struct Clip {
    // One cell each, in gridLayout's order, labelled with their names. Their times are the
    // audio's: frame k shows each head at t0 + k / fps (MotionClip::sample).
    std::vector<MotionClip> heads;
    const Signal* audio = nullptr;            // the take's audio from time 0; [t0, t1) goes into an MP4 (null: no sound)
    const std::vector<float>* jaw = nullptr;  // jawOpen per video frame from time 0 (jawFromAudio at the same fps); null: closed
    double t0 = 0, t1 = 0;                    // seconds
};

struct ClipProgress {
    long frame = 0;       // frames done in this clip
    long frames = 0;      // frames of this clip
    double seconds = 0;   // since the first frame
};

// Time spent, for a log line (the loop's thread: drawing includes waiting for the rasteriser,
// read-back is the resolve and glReadPixels, filter the FXAA pass, writing is handing the frame to the encoder's
// queue or writing the PNG).
struct ClipStats {
    long frames = 0;
    double seconds = 0;
    double drawSeconds = 0, readSeconds = 0, filterSeconds = 0, labelSeconds = 0, writeSeconds = 0;
    bool video = false;   // an MP4 (else PNG frames)
    VideoStats encoder;   // the MP4 encoder thread's
};

// The number of video frames of [t0, t1) at fps: round((t1 - t0) * fps), at least 1.
long clipFrames(double t0, double t1, int fps);

// Whether `out` names an MP4 (by its extension, any case); anything else is a folder of PNGs.
bool isVideoFile(const std::string& out);

// Samples [round(t0 * rate), + round((t1 - t0) * rate)) of `audio`, zeros past its end.
Signal audioPart(const Signal& audio, double t0, double t1);

// The level of detail for `heads` heads of `model` in a grid filling width x height: the
// triangle ratio lodRatioForHeight gives for one cell's head height on screen.
double gridLodRatio(const HeadModel& model, int heads, int width, int height);

class ClipRenderer {
public:
    // Uploads the model and makes the offscreen target, on the current GL context.
    ClipRenderer(HeadModel model, const ClipSettings& settings);
    ~ClipRenderer();
    ClipRenderer(const ClipRenderer&) = delete;
    ClipRenderer& operator=(const ClipRenderer&) = delete;

    // Renders clipFrames(t0, t1, fps) frames of `clip` into `out` (isVideoFile: an MP4, else a
    // folder made if missing), calling `progress` every progressEvery frames and at the last.
    // Throws what VideoWriter and writePng throw; an MP4 left unfinished is removed.
    ClipStats render(const Clip& clip, const std::string& out, const std::function<void(const ClipProgress&)>& progress = {});

    const HeadModel& model() const { return model_; }
    const ClipSettings& settings() const { return settings_; }  // aa resolved (never kAuto)
    // One line for a command's log: "anti-aliasing: fxaa (auto: software GL 'llvmpipe (...)')".
    const std::string& antiAliasingLine() const { return aaLine_; }

private:
    HeadModel model_;
    std::string aaLine_;  // before settings_: resolving settings_ writes it
    ClipSettings settings_;
    struct Gl;
    std::unique_ptr<Gl> gl_;
};

}  // namespace headmotion::render
