#include "test_support.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "headmotion/error.h"
#include "headmotion/table.h"

namespace headmotion::test {

namespace fs = std::filesystem;

std::string inputErrorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

TempDir::TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "headmotion-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeFile(const std::string& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << content;
}

bool fileExists(const std::string& path) {
    std::error_code ec;
    return fs::exists(path, ec);
}

CommandResult run(const std::string& commandLine) {
    TempDir tmp;
    const std::string outPath = tmp.file("out"), errPath = tmp.file("err");
    const std::string full = "( " + commandLine + " ) > " + shellQuote(outPath) + " 2> " + shellQuote(errPath) + " < /dev/null";
    const int status = std::system(full.c_str());
    CommandResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    return r;
}

CommandResult runCli(const std::string& args) { return run(shellQuote(HEADMOTION_CLI) + " " + args); }

std::string sharedDir() { return headmotion::sharedDirectory(); }

std::string realTakeWav() {
    const std::string d = sharedDir();
    const std::string p = d + "/data/zeggs-067-speech2/067_Speech_2_x_1_0.wav";
    return !d.empty() && fileExists(p) ? p : std::string();
}

std::string realTakeBvh() {
    const std::string d = sharedDir();
    const std::string p = d + "/data/zeggs-067-speech2/067_Speech_2_x_1_0.bvh";
    return !d.empty() && fileExists(p) ? p : std::string();
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        if (c == '\'') q += "'\\''";
        else q += c;
    }
    return q + "'";
}

}  // namespace headmotion::test
