#include <cstdio>

#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/synth.h"

namespace headmotion::cli {

static int runSynth(const Args& args) {
    const double minutes = args.number("minutes", 2.0);
    if (!(minutes > 0) || minutes > 48 * 60) throw UsageError("headmotion synth: --minutes must be in (0, 2880]");
    const long seed = args.integer("seed", 1);
    if (seed < 0) throw UsageError("headmotion synth: --seed must be >= 0");
    SynthOptions options;
    options.voice = args.get("voice", "auto");
    if (options.voice != "auto" && options.voice != "espeak" && options.voice != "builtin")
        throw UsageError("headmotion synth: --voice must be auto, espeak or builtin");
    options.lagMs = args.number("lag-ms", 0.0);
    if (!(options.lagMs >= 0.0 && options.lagMs <= 2000.0)) throw UsageError("headmotion synth: --lag-ms must be in [0, 2000]");
    options.rule = args.get("rule", "energy");
    const SynthReport r = synthCorpus(minutes, uint64_t(seed), args.get("out"), options);
    std::printf("synth: %zu takes, %.1f s (%.1f s speech, %d utterances, %s) in %s; rule in %s\n", r.takes.size(),
                r.totalSeconds, r.speechSeconds, r.utterances, r.engine.c_str(), r.outDir.c_str(), r.ruleFile.c_str());
    return 0;
}

Command synthCommand() {
    return {{"synth",
             "A synthetic corpus (16 kHz WAV + 100 fps BVH + segments per take) whose head pitch follows the\n"
             "speech's smoothed log energy (with --lag-ms, that many ms later), plus a seeded yaw sway and\n"
             "roll noise (rule.txt).",
             {{"minutes", "N", "corpus length in minutes (default 2)"},
              {"seed", "S", "random seed (default 1); the same seed gives the same files"},
              {"voice", "V", "auto (espeak-ng when installed) | espeak | builtin"},
              {"lag-ms", "L", "the planted pitch follows the speech by L ms (default 0: same frame; 10 ms steps)"},
              {"rule", "R", "energy (default) | onset: nods on rises of loudness | two-axis: the yaw follows too,\n"
                            "100 ms after the nod (rule.txt states the rule)"},
              {"out", "DIR", "output folder"}}},
            runSynth};
}

}  // namespace headmotion::cli
