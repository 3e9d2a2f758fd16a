// headmotion experiment: the paper's whole evaluation (core/experiment.h).
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "commands.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/experiment.h"
#include "headmotion/metrics.h"

namespace headmotion::cli {

static int runExperimentCommand(const Args& args) {
    ExperimentOptions o;
    for (const auto& t : args.all("take")) o.takes.push_back(parseTake(t));
    if (o.takes.empty()) args.fail("at least one --take AUDIO:MOTION is needed");
    o.split = parseSplit(args.get("split", "time:0.7,0.15,0.15"));
    validateSplit(o.split, int(o.takes.size()));
    // Every option's form is checked (exit 1) before the config file is read (exit 2).
    const double alpha = args.number("alpha", 1.0);
    if (!(alpha >= 0)) args.fail("--alpha must be >= 0, got '" + args.get("alpha") + "'");
    const long seed = args.integer("seed", 1);
    if (seed < 0) args.fail("--seed must be >= 0, got '" + args.get("seed") + "'");
    const long threads = args.integer("threads", 0, 0, 1024);
    int ccaContext = 0;
    if (args.has("cca-context") && args.get("cca-context") == "auto") {
        ccaContext = kCcaContextAuto;
    } else if (args.has("cca-context")) {
        const std::string k = args.get("cca-context");
        char* end = nullptr;
        const long v = std::strtol(k.c_str(), &end, 10);
        if (k.empty() || *end != '\0' || v < 0 || v > kMaxCcaContextFrames)
            args.fail("--cca-context must be auto or frames in [0, " + std::to_string(kMaxCcaContextFrames) + "], got " + k);
        ccaContext = int(v);
    }
    const std::optional<LocalCcaFit> fit = localCcaFit(args);
    o.config = args.has("config") ? loadConfig(args.get("config")) : ExperimentConfig{};
    if (fit) o.config.metrics.fit = *fit;
    if (args.has("alpha")) o.config.cccae.alpha = alpha;
    if (args.has("seed")) o.config.seed = uint64_t(seed);
    if (args.has("threads")) o.config.threads = int(threads);
    if (args.has("cca-context")) o.config.cccae.ccaContext = ccaContext;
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
    if (fit) o.commandLine += " --local-cca-fit " + args.get("local-cca-fit");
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
             {{"take", "A.wav:M.bvh", "a take: audio and motion (BVH or CSV), optionally :SEGMENTS.csv", true},
              {"split", "S", "takes:TRAIN/VALID/TEST (take indices, e.g. takes:0,1/2/3), time:0.7,0.15,0.15 (default) or kfold:K (K-fold cross-validation, docs/pipeline.md)"},
              {"alpha", "A", "weight of the CCA term of the CCCAE (default 1; 0 = plain AE)"},
              {"config", "C.json", "parameters (assets/default-config.json lists them all); unknown keys are errors"},
              {"seed", "S", "random seed (default 1); the same seed gives the same tables at any thread count"},
              {"threads", "N", "threads, 0 to 1024 (default 0 = all cores)"},
              {"cca-context", "K|auto", "the CCCAE's CCA term sees ±K frames (0 to 100) of bottleneck through a learned filter\n"
                                        "(default 0 = the paper's same frame; auto = from the training split's lag analysis)"},
              localCcaFitOption(),
              {"quick", "", "few epochs: a smoke test"},
              {"out", "DIR", "output folder (replaced only when the run succeeds)"}}},
            runExperimentCommand};
}

}  // namespace headmotion::cli
