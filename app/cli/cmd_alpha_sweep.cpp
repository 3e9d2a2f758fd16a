// headmotion alpha-sweep: the CCCAE and M_CCCAE trained again for several alphas, each from the
// experiment's pre-trained autoencoder with its own budget, saved under DIR/alpha/<alpha>/
// (core/alpha_sweep.h), then DIR/alpha_sweep.csv and its figure, in one run of the run shell.
// --local-cca-fit scores under another fit; the models do not depend on it, so saved alphas
// are rescored, not trained again.
#include <cstdio>

#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/alpha_sweep.h"

namespace headmotion::cli {

static int runAlphaSweepCommand(const Args& args) {
    const std::string dir = args.get("experiment");
    std::vector<double> alphas;
    try {
        alphas = parseAlphaList(args.get("alpha"));
    } catch (const InputError& e) {  // a malformed list is the option's text, not the data: exit 1
        args.fail(e.what());
    }
    const int threads = int(args.integer("threads", 0, 0, 1024));
    const std::optional<LocalCcaFit> fit = localCcaFit(args);
    // Everything is read (models, audio, every saved alpha) before anything is trained or written.
    AlphaSweep sweep(openExperimentFolder(dir), threads, {}, fit);
    const char* fitName = localCcaFitName(sweep.metrics().fit);
    progress("alpha-sweep: " + std::to_string(alphas.size()) + " alpha value(s), " + std::to_string(sweep.threads()) +
             " threads; each starts from " + sweep.startsFrom() + ": " + sweep.budget().describe() + "; local CCA fitted '" + fitName + "'");
    AlphaSweepHooks h;
    h.cancel = InterruptGuard::flag();
    h.onProgress = [](const AlphaProgress& p) { progress(p.line); };
    h.onLog = [](const std::string& line) { progress(line); };
    std::vector<const AlphaResult*> done;
    try {
        InterruptGuard interrupt;
        done = sweep.run(alphas, h, true);
    } catch (...) {
        std::fprintf(stderr, "\n");
        throw;
    }
    std::fprintf(stderr, "\n");
    if (done.size() < alphas.size() || h.cancel->load()) {
        std::fprintf(stderr, "alpha-sweep: cancelled; the %zu alpha value(s) finished are saved in %s, nothing else was written\n",
                     done.size(), sweep.folder().paths.alphaRoot().c_str());
        return 130;
    }
    for (const AlphaResult* r : done)
        for (const char* system : {"cccae", "cccae_pf"})
            if (const Table2Row* row = r->score(system, kTest))
                std::printf("alpha %-6s test %-9s NMSE %.3f  local CCA (%s) %.3f [%.3f, %.3f]  %s\n", alphaText(r->alpha).c_str(), system,
                            row->nmse, fitName, row->localCca, row->low, row->high, r->saved ? "(saved)" : ("(trained in " + std::to_string(long(r->seconds + 0.5)) + " s)").c_str());
    std::printf("alpha-sweep: %s and %s/alpha_sweep.pdf, .svg, .png\n", sweep.folder().paths.alphaSweep().c_str(), sweep.folder().paths.figuresDir().c_str());
    return 0;
}

Command alphaSweepCommand() {
    return {{"alpha-sweep",
             "Trains the CCCAE and M_CCCAE again for each alpha, every one from the experiment's pre-trained\n"
             "autoencoder with the experiment's epoch budget and seeded by (seed, alpha) alone, so a result does not\n"
             "depend on the order; saves each under DIR/alpha/<alpha>/ (reused when there) and writes DIR/alpha_sweep.csv\n"
             "and DIR/figures/alpha_sweep.{pdf,svg,png}. Another --local-cca-fit rescores a saved alpha (its models do not depend\n"
             "on the fit), never trains it again.",
             {{"experiment", "DIR", "an experiment folder (headmotion experiment --out DIR)"},
              {"alpha", "A,B,...", "alpha values in 0-100, e.g. 0,0.25,0.5,1,2,4 (to the thousandth)"},
              {"threads", "N", "threads, 0 to 1024 (default: the experiment's; the results are the same at any)"},
              localCcaFitOption()}},
            runAlphaSweepCommand};
}

}  // namespace headmotion::cli
