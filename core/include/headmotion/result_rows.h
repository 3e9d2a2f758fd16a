// The rows of the experiment's result tables as plain values (table1.csv, table2.csv, sd.csv,
// chance.csv, the local CCA curves, the split summaries), with no dependency beyond the standard
// library, so anything that reads or shows results (the folder model, the viewer, the sweep)
// needs none of the code that computes or writes them (report.h).
#pragma once
#include <string>
#include <vector>

namespace headmotion {

// Table 1: a speech feature against the head motion.
// Table 1's speech features, in the table's order (the one list; pipeline.h maps them to the
// experiment's feature tracks).
inline constexpr int kTable1FeatureCount = 6;
inline constexpr const char* kTable1Features[kTable1FeatureCount] = {"f0e", "fbank", "mfcc", "waveform", "w_ae", "w_cccae"};

struct Table1Row {
    std::string feature;   // one of kTable1Features
    std::string split;     // "train", "valid", "test"
    double localCca = 0;   // raw local CCA
    double low = 0, high = 0;  // 95 % bootstrap interval over windows
    double shiftedMean = 0;    // mean local CCA against circularly shifted motion
    double chanceCorrected = 0;  // localCca − shiftedMean
    int windows = 0;
    // 0: the paper's rows (feature and motion of the same frame). Else the feature at t − lag
    // against the motion at t: with a CCA context the experiment adds a row per feature and split
    // at the training split's coupling lag (couplingLagFrames, cca_context.h).
    int lagMs = 0;
};

// Table 2: a system's prediction against the ground truth.
struct Table2Row {
    std::string system;    // an id of systems.h: "mfcc", "ae", "cccae", "mfcc_pf", …
    std::string split;
    int take = -1;         // the take's index (config.json) for a per-take row; -1 pooled
    double nmse = 0;
    double localCca = 0, low = 0, high = 0;
    double globalCca = 0;  // first canonical correlation over all evaluated frames
    double pValue = 0;     // against the split's chance distribution
    int windows = 0;
};

// A system's pooled local CCA on one split under one definition (metrics.h LocalCcaFit, by its
// name), with that definition's own chance and p-value: the three definitions side by side.
struct FitRow {
    std::string fit;       // "window", "sequence", "train"
    std::string system;
    std::string split;
    double localCca = 0, low = 0, high = 0;
    double chanceMean = 0, chanceP95 = 0, pValue = 0;
    int windows = 0;
};

struct ChanceRow {
    std::string split;
    double mean = 0, p95 = 0;
    std::vector<long> shifts;
    std::vector<double> values;
};

struct SdRow {
    std::string system;    // "groundtruth" or a system
    int axis = 0;          // 0 rx, 1 ry, 2 rz
    double sd = 0;         // rad (test split, speaking frames)
    double sdVelocity = 0; // rad/s
};

struct LocalCcaCurve {
    std::string system;
    std::vector<double> seconds;  // window centre, seconds from the start of the split
    std::vector<double> scores;
};

struct SplitSummary {
    std::string split;
    double seconds = 0;
    long frames = 0, speakingFrames = 0;
    std::string what;  // e.g. "take 0, 0.0–48.2 s" or "takes 2"
};

}  // namespace headmotion
