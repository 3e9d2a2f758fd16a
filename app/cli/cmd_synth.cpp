#include "commands.h"
#include "headmotion/error.h"
namespace headmotion::cli {
static int runsynth(const Args&) { throw UsageError("headmotion synth: not wired yet"); }
Command synthCommand() { return {{"synth", "(being built)", {}}, runsynth}; }
}  // namespace headmotion::cli
