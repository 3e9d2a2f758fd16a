#include <cstdio>

#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/synth.h"

namespace headmotion::cli {

static int runSynth(const Args& args) {
    const double minutes = args.number("minutes", 2.0, 0.05, 1440);
    const long seed = args.integer("seed", 1);
    if (seed < 0) args.fail("--seed must be >= 0, got '" + args.get("seed") + "'");
    SynthOptions options;
    options.voice = args.word("voice", "auto", {"auto", "espeak", "builtin"});
    options.lagMs = args.number("lag-ms", 0.0, 0, 2000);
    options.rule = args.word("rule", "energy", synthRules());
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
             {{"minutes", "N", "corpus length in minutes, 0.05 to 1440 (default 2)"},
              {"seed", "S", "random seed (default 1); the same seed gives the same files"},
              {"voice", "V", "auto (espeak-ng when installed) | espeak | builtin"},
              {"lag-ms", "L", "the planted pitch follows the speech by L ms, 0 to 2000 (default 0: same frame; 10 ms steps)"},
              {"rule", "R", "energy (default) | onset: nods on rises of loudness | two-axis: the yaw follows too,\n"
                            "100 ms after the nod (rule.txt states the rule)"},
              {"out", "DIR", "output folder"}}},
            runSynth};
}

}  // namespace headmotion::cli
