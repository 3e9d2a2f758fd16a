// The command line of headmotion-gui.
#pragma once
#include <string>
#include <vector>

namespace headmotion::gui {

struct Options {
    std::string experiment, audio, head, screenshot;
    std::vector<std::pair<std::string, std::string>> motions;  // name, file
    long frames = 0;            // > 0: run this many frames, then exit (with --screenshot: save it)
    int width = 1600, height = 900;
    double lod = -1;            // < 0: chosen from the number of heads
    bool play = false;
};

// UsageError with a one-line message for a bad command line; `help` set for --help.
Options parseOptions(int argc, char** argv, bool& help);
extern const char* const kUsage;

}  // namespace headmotion::gui
