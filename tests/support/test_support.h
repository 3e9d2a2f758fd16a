// Helpers shared by the tests: temporary folders, running the CLI, the ../shared data.
//
// Slow tests: a test that trains networks to convergence or runs a whole experiment is named
// Slow_<Name> (TEST(Experiment, Slow_PlantedSignalSmall)). ctest labels every such name `slow`
// (tests/label_tests.cmake), and scripts/test.sh leaves them out of the sanitizer stage, so the
// label goes wherever the test is renamed or moved.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace headmotion::test {

// Scores recomputed from an experiment folder's CSVs against its table2.csv: the tracks are
// written with 9 significant digits (float-exact), which parsed as doubles differ from the
// floats by up to 5e-10 relative; a canonical pair fitted once on the stretch carries that into
// the scores at about 1e-9.
constexpr double kCsvTolerance = 1e-8;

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

// A full-body test avatar written as a .glb (test_avatar.cpp), in metres, facing +Z, in T-pose:
// joints Hips -> Spine -> Neck -> Head, Spine -> LeftArm and RightArm along +X and -X, Hips ->
// LeftUpLeg and RightUpLeg. Each part is a box skinned to its joint (the top of the neck half
// to Head); the head, an ellipsoid kAvatarHeadHeight tall about y = kAvatarHeadCentreY, is
// primitive 0 in skin colour, everything else primitive 1 in blue; a morph target `jawOpen`
// lowers the chin. skinned = false: one rigid mesh and no other node (a scanned statue);
// jawMorph = false: no morph target. jawBone (skinned only): a joint Jaw under Head at the
// jaw's hinge, which the chin's vertices are skinned to (with or without the morph target).
struct TestAvatarOptions {
    bool skinned = true;
    bool jawMorph = true;
    bool jawBone = false;
};
constexpr float kAvatarHeadHeight = 0.23f, kAvatarHeadCentreY = 1.66f;
void writeTestAvatar(const std::string& path, const TestAvatarOptions& options = {});

}  // namespace headmotion::test

#include "headmotion/experiment_dir.h"

namespace headmotion::test {

// A finished-looking experiment folder, no training: config.json (the default settings with
// `alpha`, and the data record of the takes and pieces) and every piece's ground truth and
// predictions, written by core's own writers (experiment_dir.h, motion_csv.h). Track values:
// rx = 0.1 sin(f t + take), ry = 0.15 sin(0.7 f t), rz = 0.05 cos(f t); speaking where
// sin(2π 0.4 t) > −0.3; f = 1.3 for the ground truth, `systems` gives each system's f.
struct FakeExperiment {
    std::vector<std::string> audio;          // per take (the motion is recorded as "<audio>.bvh")
    std::vector<ExperimentPiece> pieces;
    std::vector<std::pair<std::string, double>> systems = {{"ae", 0.5}, {"cccae", 2.1}, {"mfcc", 3.3}};
    double alpha = 1.0;
};
void writeFakeExperiment(const std::string& dir, const FakeExperiment& spec);

}  // namespace headmotion::test

#include <cstdint>

#include <Eigen/Core>

#include "headmotion/config.h"

namespace headmotion::test {

// A rows x cols matrix of independent standard normal values, from std::mt19937_64(seed).
Eigen::MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed);

// The experiment's shapes scaled down for tests. smallConfig: 128/64-unit nets trained for
// `epochs` (seconds per experiment in Release; not passed through quickConfig). tinyConfig:
// 64/32 units, a 12-unit bottleneck and --quick's budget (a few seconds per alpha).
ExperimentConfig smallConfig(int epochs);
ExperimentConfig tinyConfig();

}  // namespace headmotion::test
