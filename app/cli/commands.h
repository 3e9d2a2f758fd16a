// The headmotion subcommands. Each lives in its own cmd_<name>.cpp and returns its spec and
// entry point; main.cpp only dispatches and turns exceptions into exit codes.
#pragma once
#include <vector>

#include "args.h"

namespace headmotion::cli {

struct Command {
    CommandSpec spec;
    int (*run)(const Args& args);
};

Command infoCommand();
Command featuresCommand();
Command motionCommand();
Command synthCommand();
Command experimentCommand();
Command alphaSweepCommand();
Command predictCommand();
Command exportCommand();
Command mushraAnalyzeCommand();
#ifdef HEADMOTION_HAVE_RENDER
Command renderCommand();
Command mushraCommand();
#endif
#ifdef HEADMOTION_HAVE_UI
Command screenshotCommand();
#endif

// Writes a one-line progress message to stderr (overwritten in place on a terminal).
void progress(const std::string& message);

}  // namespace headmotion::cli
