#include "commands.h"
#include "headmotion/error.h"
namespace headmotion::cli {
static int runinfo(const Args&) { throw UsageError("headmotion info: not wired yet"); }
Command infoCommand() { return {{"info", "(being built)", {}}, runinfo}; }
}  // namespace headmotion::cli
