// headmotion experiment: the paper's whole evaluation (core/experiment.h).
#include <cstdio>

#include "commands.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/experiment.h"

namespace headmotion::cli {

static int runExperimentCommand(const Args& args) {
    ExperimentOptions o;
    for (const auto& t : args.all("take")) o.takes.push_back(parseTake(t));
    if (o.takes.empty()) throw UsageError("headmotion experiment: at least one --take AUDIO:MOTION is needed");
    o.split = parseSplit(args.get("split", "time:0.7,0.15,0.15"));
    validateSplit(o.split, int(o.takes.size()));
    o.config = args.has("config") ? loadConfig(args.get("config")) : ExperimentConfig{};
    if (args.has("alpha")) {
        const double a = args.number("alpha", 1.0);
        if (!(a >= 0)) throw UsageError("headmotion experiment: --alpha must be >= 0");
        o.config.cccae.alpha = a;
    }
    if (args.has("seed")) {
        const long s = args.integer("seed", 1);
        if (s < 0) throw UsageError("headmotion experiment: --seed must be >= 0");
        o.config.seed = uint64_t(s);
    }
    if (args.has("threads")) {
        const long t = args.integer("threads", 0);
        if (t < 0 || t > 1024) throw UsageError("headmotion experiment: --threads must be in [0, 1024]");
        o.config.threads = int(t);
    }
    if (args.has("cca-context")) {
        const std::string k = args.get("cca-context");
        if (k == "auto") {
            o.config.cccae.ccaContext = kCcaContextAuto;
        } else {
            const long v = args.integer("cca-context", 0);
            if (v < 0 || v > kMaxCcaContextFrames)  // exit 2, as issue 13 asks of a bad value here
                throw InputError("headmotion experiment: --cca-context must be auto or frames in [0, " +
                                 std::to_string(kMaxCcaContextFrames) + "], got " + k);
            o.config.cccae.ccaContext = int(v);
        }
    }
    if (args.has("quick")) o.config = quickConfig(o.config);
    o.outDir = args.get("out");
    o.commandLine = "headmotion experiment";
    for (const auto& t : args.all("take")) o.commandLine += " --take " + t;
    o.commandLine += " --split " + o.split.text;
    if (args.has("alpha")) o.commandLine += " --alpha " + args.get("alpha");
    if (args.has("config")) o.commandLine += " --config " + args.get("config");
    if (args.has("seed")) o.commandLine += " --seed " + args.get("seed");
    if (args.has("threads")) o.commandLine += " --threads " + args.get("threads");
    if (args.has("cca-context")) o.commandLine += " --cca-context " + args.get("cca-context");
    if (args.has("quick")) o.commandLine += " --quick";
    o.commandLine += " --out " + o.outDir;
    o.cancel = InterruptGuard::flag();
    o.progress = progress;
    InterruptGuard interrupt;
    try {
        const ExperimentResults r = runExperiment(o);
        std::fprintf(stderr, "\n");
        for (const auto& row : r.table2)
            if (row.split == "test")
                std::printf("test %-9s NMSE %.3f  local CCA %.3f [%.3f, %.3f]  p %.3f\n", row.system.c_str(), row.nmse, row.localCca,
                            row.low, row.high, row.pValue);
        for (const auto& c : r.chance)
            if (c.split == "test") std::printf("test chance     mean %.3f  95th percentile %.3f\n", c.mean, c.p95);
        std::printf("experiment: done in %.0f s; report in %s/report.md\n", r.seconds, o.outDir.c_str());
        return 0;
    } catch (const Cancelled& e) {
        std::fprintf(stderr, "\nexperiment: %s; nothing was written to %s\n", e.what(), o.outDir.c_str());
        return 130;
    } catch (...) {
        std::fprintf(stderr, "\n");
        throw;
    }
}

Command experimentCommand() {
    return {{"experiment",
             "The paper's whole evaluation: trains the AE and the CCCAE on waveform frames, the regression nets\n"
             "M_MFCC, M_AE, M_CCCAE and the post-filter, and writes Table 1, Table 2, the SD figure, predictions,\n"
             "the chance distribution, report.md, config.json and the models into --out (complete or not at all).",
             {{"take", "A.wav:M.bvh", "a take: audio and motion (BVH or CSV), optionally :SEGMENTS.csv; repeatable", true},
              {"split", "S", "takes:TRAIN/VALID/TEST (take indices, e.g. takes:0,1/2/3), time:0.7,0.15,0.15 (default) or kfold:K (K-fold cross-validation, docs/pipeline.md)"},
              {"alpha", "A", "weight of the CCA term of the CCCAE (default 1; 0 = plain AE)"},
              {"config", "C.json", "parameters (assets/default-config.json lists them all); unknown keys are errors"},
              {"seed", "S", "random seed (default 1); the same seed gives the same tables at any thread count"},
              {"threads", "N", "threads (default 0 = all cores)"},
              {"cca-context", "K|auto", "the CCCAE's CCA term sees ±K frames of bottleneck through a learned filter\n"
                                        "(default 0 = the paper's same frame; auto = from the training split's lag analysis)"},
              {"quick", "", "few epochs: a smoke test"},
              {"out", "DIR", "output folder (replaced only when the run succeeds)"}}},
            runExperimentCommand};
}

}  // namespace headmotion::cli
