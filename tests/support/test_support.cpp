#include "test_support.h"
#include "build_paths.h"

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

#include <cmath>
#include <filesystem>

#include "headmotion/motion_csv.h"
#include "headmotion/table.h"

namespace headmotion::test {

void writeFakeExperiment(const std::string& dir, const FakeExperiment& spec) {
    std::filesystem::create_directories(dir + "/predictions");
    ExperimentRecord r;
    r.config.cccae.alpha = spec.alpha;
    r.split = "fake";
    for (const std::string& a : spec.audio) r.takes.push_back({a, a + ".bvh", ""});
    r.pieces = spec.pieces;
    const ExperimentPaths paths{dir};
    writeFileAtomically(paths.config(), [&](std::ostream& o) { o << recordJson(r); });
    auto track = [&](int split, double f) {
        MotionTrack m;
        m.hasSpeaking = m.hasTake = true;
        for (const ExperimentPiece& p : r.pieces)
            if (p.split == split)
                for (Eigen::Index i = 0; i < p.frames; ++i) {
                    const double t = double(p.start + i) / 100.0;
                    m.time.push_back(t);
                    m.take.push_back(p.take);
                    m.speaking.push_back(std::sin(2 * M_PI * 0.4 * t) > -0.3 ? 1 : 0);
                }
        m.rotvec.resize(3, Eigen::Index(m.time.size()));
        for (std::size_t i = 0; i < m.time.size(); ++i) {
            const double t = m.time[i];
            m.rotvec.col(Eigen::Index(i)) << 0.1 * std::sin(f * t + m.take[i]), 0.15 * std::sin(0.7 * f * t), 0.05 * std::cos(f * t);
        }
        return m;
    };
    for (int s = 0; s < kSplitCount; ++s) {
        if (!r.hasSplit(s)) continue;
        writeMotionCsv(paths.truth(s), track(s, 1.3));
        for (const auto& [id, f] : spec.systems) writeMotionCsv(paths.prediction(id, s), track(s, f));
    }
}

}  // namespace headmotion::test

#include <random>

namespace headmotion::test {

Eigen::MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n;
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
    return m;
}

ExperimentConfig smallConfig(int epochs) {
    ExperimentConfig c;
    c.threads = 2;
    c.cccae.encoderHidden = {128, 64};
    c.cccae.train = {epochs, 512, 4, 1, 1e-3};
    c.regression.hidden = {128, 128};
    c.regression.train = {epochs, 256, 4, 1, 5e-4};
    c.regression.pretrainFrames = 2048;
    c.postfilter.hidden = {64, 32};
    c.postfilter.train = {epochs, 256, 4, 1, 1e-3};
    c.metrics.bootstrap = 200;
    return c;
}

ExperimentConfig tinyConfig() {
    ExperimentConfig c;
    c.threads = 2;
    c.cccae.encoderHidden = {64, 32};
    c.cccae.bottleneck = 12;
    c.cccae.train = {2, 512, 2, 1, 1e-3};
    c.regression.context = 10;
    c.regression.hidden = {64, 64};
    c.regression.train = {2, 256, 2, 1, 5e-4};
    c.regression.pretrainFrames = 1024;
    c.postfilter.hidden = {32, 16};
    c.postfilter.train = {2, 256, 2, 1, 1e-3};
    c.metrics.bootstrap = 100;
    return quickConfig(c);
}

}  // namespace headmotion::test
