#include "commands.h"
#include "headmotion/error.h"
namespace headmotion::cli {
static int runmotion(const Args&) { throw UsageError("headmotion motion: not wired yet"); }
Command motionCommand() { return {{"motion", "(being built)", {}}, runmotion}; }
}  // namespace headmotion::cli
