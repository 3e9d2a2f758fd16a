// The paper's whole evaluation in one call: `headmotion experiment`.
//
//   ExperimentOptions o;
//   o.takes = {parseTake("a.wav:a.bvh")};  o.split = parseSplit("time:0.7,0.15,0.15");
//   o.outDir = "out/experiment";  o.config = ExperimentConfig{};
//   ExperimentResults r = runExperiment(o);
//
// Steps (each a stage of pipeline.h): load each take (audio → 4 kHz mono; motion → 100 Hz
// rotation vectors of the head; durations aligned to the shorter), speaking mask (VAD on the
// audio, or the take's segments file), split into pieces (whole takes, or each take cut in time;
// kfold:K is K such runs and their pooled test split, kfold.h), features (waveform, MFCC-39,
// FBank-27, F0+E-6); pre-train the waveform autoencoder once, fine-tune it with alpha = 0 (AE)
// and with alpha (CCCAE); extract W_AE and W_CCCAE; train M_MFCC, M_AE, M_CCCAE on ±25 frames of
// their features; the post-filter on clean training motion; predict every piece; score: Table 1
// (local CCA of each feature with the motion, chance-corrected), Table 2 (NMSE, local CCA with a
// bootstrap interval, global CCA, p-value against the chance distribution of circular shifts),
// SD per axis (Figure 2); write figures, report, models.
//
// Outputs go to "<outDir>.tmp-<pid>" and the folder is renamed to outDir only when everything
// is written; an existing outDir is replaced only then (kept until that moment), so a failed or
// cancelled run leaves it untouched, and parent folders the run created are removed again.
// Metrics use only the speaking frames of each split. A split holding several pieces (takes,
// or one piece per take) is scored by the pipeline's scorer: local-CCA windows inside each
// piece, pooled window by window, so no window straddles a take boundary.
#pragma once
#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/report.h"

namespace headmotion {

struct TakeSpec {
    std::string audio, motion, segments;  // segments optional ("" = VAD on the audio)
};
// "A.wav:M.bvh" or "A.wav:M.bvh:S.csv" (UsageError otherwise).
TakeSpec parseTake(const std::string& text);

struct SplitSpec {
    enum class Kind { Takes, Time, Kfold } kind = Kind::Time;
    std::vector<int> train, valid, test;          // take indices (Kind::Takes)
    double trainFraction = 0.7, validFraction = 0.15, testFraction = 0.15;  // Kind::Time
    int folds = 0;                                // Kind::Kfold: K (kfold.h has the fold rule)
    int fold = 0;                                 // Kind::Kfold: 0 = the whole cross-validation;
                                                  // 1..K = one fold's ordinary run (kfold.cpp)
    std::string text;                             // as given
};
// "takes:0,1/2/3", "time:0.7,0.15,0.15" or "kfold:K" (integer K >= 2); UsageError naming the
// problem. validate() checks indices against the take count.
SplitSpec parseSplit(const std::string& text);
void validateSplit(const SplitSpec& split, int takes);

// Ctrl-C: the run stopped at the cancel flag; nothing was written to outDir.
class Cancelled : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct ExperimentOptions {
    std::vector<TakeSpec> takes;
    SplitSpec split;
    ExperimentConfig config;                        // already with --alpha/--seed/--quick applied
    std::string outDir;
    std::string commandLine;                        // recorded in the report and log
    const std::atomic<bool>* cancel = nullptr;      // checked between batches and stages
    std::function<void(const std::string&)> progress;  // one-line status (stage, epoch, loss, CCA, time left)
    std::function<void(const std::string&)> log;       // every log line (also written to log.txt)
    std::function<void(const std::string&)> warning;   // what the user should see (e.g. audio and motion lengths differ)
};

ExperimentResults runExperiment(const ExperimentOptions& options);

}  // namespace headmotion
