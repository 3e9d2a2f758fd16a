// Helpers shared by the tests: temporary folders, running the CLI, the ../shared data.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace headmotion::test {

// A fresh folder under /tmp, removed when the object goes out of scope.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }

private:
    std::string path_;
};

struct CommandResult {
    int exitCode = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};

// Runs a shell command line, capturing stdout and stderr.
CommandResult run(const std::string& commandLine);

// Runs build/headmotion with the given argument string (already shell-quoted as needed).
CommandResult runCli(const std::string& args);

std::string readFile(const std::string& path);
void writeFile(const std::string& path, const std::string& content);
bool fileExists(const std::string& path);

// ../shared paths; empty string when ../shared is not there (tests then GTEST_SKIP).
std::string sharedDir();
std::string realTakeWav();  // shared/data/zeggs-067-speech2/067_Speech_2_x_1_0.wav
std::string realTakeBvh();

// The message of the headmotion::InputError that f throws, or "(no InputError)".
std::string inputErrorOf(const std::function<void()>& f);

// Single-quotes a string for the shell.
std::string shellQuote(const std::string& s);

}  // namespace headmotion::test
