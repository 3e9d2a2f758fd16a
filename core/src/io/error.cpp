#include "headmotion/error.h"

#include <cstdlib>

namespace headmotion {

void failInput(const std::string& file, const std::string& place, const std::string& what) {
    std::string msg = file;
    if (!place.empty()) msg.append(":").append(place);
    msg.append(": ").append(what);
    // One line, whatever the caller put in: a newline would split the message in logs.
    for (char& c : msg)
        if (c == '\n' || c == '\r') c = ' ';
    throw InputError(msg);
}

std::string atLine(long line) { return "line " + std::to_string(line); }
std::string atField(long line, long field) {
    return "line " + std::to_string(line) + ", field " + std::to_string(field);
}
std::string atFrame(long frame) { return "frame " + std::to_string(frame); }

bool libraryDiagnosticsWanted() {
    const char* v = std::getenv("HEADMOTION_VERBOSE");
    return v && *v && std::string(v) != "0";
}

}  // namespace headmotion
