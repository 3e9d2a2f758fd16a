#include "commands.h"
#include "headmotion/error.h"
namespace headmotion::cli {
static int runfeatures(const Args&) { throw UsageError("headmotion features: not wired yet"); }
Command featuresCommand() { return {{"features", "(being built)", {}}, runfeatures}; }
}  // namespace headmotion::cli
