#include <cstdio>

#include "commands.h"
#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/table.h"

namespace headmotion::cli {

static int runFeatures(const Args& args) {
    const std::string audioPath = args.get("audio");
    FeatureSet set;
    try {
        set = parseFeatureSet(args.get("set"));
    } catch (const UsageError& e) {
        args.fail(std::string("--set: ") + e.what());
    }
    const std::string out = args.get("out");
    const SpeechAudio audio = loadSpeech(audioPath);
    const Eigen::MatrixXf f = computeFeatures(set, audio.analysis);

    Table t;
    t.columns = {"time"};
    for (const auto& n : featureNames(set)) t.columns.push_back(n);
    t.rows.resize(f.cols(), f.rows() + 1);
    for (Eigen::Index i = 0; i < f.cols(); ++i) t.rows(i, 0) = double(i) / kFrameRate;
    t.rows.rightCols(f.rows()) = f.transpose().cast<double>();
    writeTable(out, t);
    std::fprintf(stderr, "%s: %lld frames x %lld %s features -> %s\n", audioPath.c_str(), (long long)f.cols(),
                 (long long)f.rows(), featureSetName(set).c_str(), out.c_str());
    return 0;
}

Command featuresCommand() {
    return {{"features",
             "Speech features at 100 frames/s on the 4 kHz mono signal (25 ms windows, 10 ms shift):\n"
             "waveform (100), mfcc (SPTK-compatible 13 + deltas = 39), fbank (26 + energy = 27),\n"
             "f0e (F0 and energy, smoothed, + deltas = 6). One row per frame, first column time.",
             {{"audio", "A", "audio file (any format libsndfile reads)"},
              {"set", "S", "waveform | mfcc | fbank | f0e"},
              {"out", "F", "output .csv (or .npy)"}}},
            runFeatures};
}

}  // namespace headmotion::cli
