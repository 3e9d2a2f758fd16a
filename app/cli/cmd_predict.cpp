// headmotion predict: head motion for any audio from a trained experiment's models.
#include <cstdio>

#include "commands.h"
#include "headmotion/audio.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/models.h"
#include "headmotion/motion_csv.h"
#include "headmotion/motion_strength.h"
#include "headmotion/systems.h"
#include "headmotion/vad.h"

namespace headmotion::cli {

static int runPredict(const Args& args) {
    const std::string system = args.get("system");
    const SystemInfo* info = findSystem(system);
    if (!info || info->postfiltered) args.fail("--system must be one of " + systemIdList(false) + " (--postfilter adds the post-filter)");
    const std::string dir = args.get("models"), audioPath = args.get("audio"), out = args.get("out");
    const long threads = args.integer("threads", 0, 0, 1024);
    const MotionStrength strength = motionStrength(args);
    const ModelSet models = loadModels(dir);
    const VadConfig vad = vadOfConfig(models.configJson, dir + "/config");
    const SpeechAudio audio = loadSpeech(audioPath);
    const Eigen::MatrixXf motion = predictMotion(models, system, audio.analysis, args.has("postfilter"), int(threads));
    const std::vector<uint8_t> speaking = voiceActivity(audio.analysis, vad);
    const MotionTrack t = predictedTrack(motion.cast<double>(), speaking);
    writeMotionCsv(out, applyStrength(t, strength));
    std::fprintf(stderr, "predict: %s, %lld frames (%.2f s) with %s -> %s\n", audioPath.c_str(), (long long)motion.cols(),
                 double(motion.cols()) / kFrameRate, systemLabel(systemId(system, args.has("postfilter"))).c_str(), out.c_str());
    return 0;
}

Command predictCommand() {
    return {{"predict",
             "Head motion (time,rx,ry,rz,speaking; radians, 100 Hz) for any audio, from the models an\n"
             "`experiment` saved in DIR/models. No motion capture needed.",
             joinOptions(std::vector<OptionSpec>{{"models", "DIR", "the models folder of an experiment (DIR/models)"},
              {"system", "S", "mfcc | ae | cccae (systems.h)"},
              {"postfilter", "", "apply the post-filter (denoising autoencoder over 50-frame windows)"},
              {"audio", "A", "audio file (any format libsndfile reads)"},
              {"threads", "N", "threads, 0 to 1024 (default 0 = all cores)"},
              {"out", "P.csv", "output .csv (or .npy)"}},
                         strengthOptions())},
            runPredict};
}

}  // namespace headmotion::cli
