// Errors that reach the user. Every message is one line: "<file>:<place>: <what>", where place
// is a line, field, frame or byte offset, so a researcher can open the file and look.
#pragma once
#include <stdexcept>
#include <string>

namespace headmotion {

// Bad input data (a file that is truncated, of the wrong type, with NaN, ...). CLI exit code 2.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Bad command-line use (unknown option, missing argument). CLI exit code 1.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Throws InputError("<file>:<place>: <what>"); place may be empty ("<file>: <what>").
[[noreturn]] void failInput(const std::string& file, const std::string& place, const std::string& what);

// "line 12", "line 12, field 3", "frame 7" — small helpers so messages read the same everywhere.
std::string atLine(long line);
std::string atField(long line, long field);
std::string atFrame(long frame);

// Whether third-party libraries may print their own diagnostics to the terminal (FFmpeg's
// encoder log, ALSA's and JACK's device probing): only when HEADMOTION_VERBOSE is set and not
// "0". Without it a user sees the project's one-line messages alone.
bool libraryDiagnosticsWanted();

}  // namespace headmotion
