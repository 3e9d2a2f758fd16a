// headmotion lag: how far the head motion lags the speech (headmotion/lag.h), as a CSV, a
// summary line per feature and axis, and lag.pdf, lag.svg and lag.png beside the CSV.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "args.h"
#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/frame_rate.h"
#include "headmotion/lag.h"
#include "headmotion/motion.h"
#include "headmotion/report.h"
#include "headmotion/vad.h"

namespace headmotion::cli {
namespace {

int runLag(const Args& args) {
    const std::string audioPath = args.get("audio"), mocap = args.get("mocap"), out = args.get("out");
    // The options' form first (exit 1); what the take allows (exit 2) once it is read.
    const double maxLag = args.number("max-lag", 1.0);
    if (!(maxLag >= 0.01 && maxLag <= 600.0)) args.fail("--max-lag must be in [0.01, 600] seconds, got " + args.get("max-lag"));
    const std::vector<std::string> features = splitList(args.get("features", "energy,f0,mfcc"));
    for (const std::string& f : features)
        if (f != "energy" && f != "f0" && f != "mfcc") args.fail("--features takes energy, f0 and mfcc, not '" + f + "'");
    if (features.empty()) args.fail("--features needs at least one of energy, f0 and mfcc");
    const bool prewhiten = args.word("prewhiten", "diff", {"diff", "none"}) == "diff";
    const SpeechAudio speech = loadSpeech(audioPath);
    const MotionTrack head = loadMotion(mocap, args.get("joint", ""));
    const int frames = frameCount(speech.analysis.samples.size());
    const std::vector<uint8_t> speaking =
        args.has("segments") ? readSegments(args.get("segments"), frames) : voiceActivity(speech.analysis);
    const LagInput input = lagInput(speech.analysis, head.rotvec, head.valid, speaking, features);
    // A lag beyond a quarter of the take pairs too few frames at its ends to mean anything.
    if (input.motion.cols() < 4 * long(std::lround(maxLag * kFrameRate)))
        failInput(mocap, "", "only " + std::to_string(input.motion.cols()) + " frames pair with the audio: --max-lag " + args.get("max-lag", "1") +
                                 " s is longer than a quarter of that");
    LagOptions options;
    options.maxLagSeconds = maxLag;
    options.prewhiten = prewhiten;
    const std::vector<LagCurve> curves = lagAnalysis(input, options);

    writeLagCsv(out, curves);
    for (const LagCurve& c : curves) std::printf("%s\n", describe(c).c_str());
    std::string stem = (std::filesystem::path(out).parent_path() / "lag").string();
    if (std::filesystem::path(out).parent_path().empty()) stem = "lag";
    writeFigure(stem, lagFigure(curves).figure);
    const std::string png = stem + ".png";
    std::fprintf(stderr, "lag: %lld frames (%lld speaking) -> %s, %s\n", (long long)input.motion.cols(),
                 (long long)std::count(speaking.begin(), speaking.begin() + input.motion.cols(), 1), out.c_str(), png.c_str());
    return 0;
}

}  // namespace

Command lagCommand() {
    return {{"lag",
             "How far the head motion lags the speech: for lags of -max..+max s in 10 ms steps, the correlation\n"
             "between each speech feature and each rotation axis over speaking frames, with a chance band from\n"
             "circular shifts. Positive lag: the motion follows the speech.",
             {{"audio", "A.wav", "the take's audio"},
              {"mocap", "M", "its motion: .bvh, .npz, .npy@FPS, .gltf/.glb, rotation CSV or marker CSV"},
              {"joint", "J", "BVH joint (default: the head by name, Head, b_head, mixamorig:Head, ...)"},
              {"features", "LIST", "energy,f0,mfcc (default all three)"},
              {"max-lag", "S", "largest lag in seconds (default 1)"},
              {"segments", "S.csv", "speaking stretches (start,end seconds) instead of the energy VAD"},
              {"prewhiten", "diff|none", "correlate frame-to-frame changes (default: diff; the peak is not smeared by each signal's smoothness) or levels"},
              {"out", "L.csv", "feature,axis,lag_ms,r,chance_low,chance_high per lag; lag.pdf/.svg/.png beside it"}}},
            runLag};
}

}  // namespace headmotion::cli
