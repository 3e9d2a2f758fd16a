// Cross-validation, --split kfold:K (the fold rule: run_spec.h; the run: experiment.h): the fold
// rule, the whole run on a short synthetic take, bad K on the command line, and the real take. The pooled metrics: test_pooled.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/experiment.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/metrics.h"
#include "headmotion/run_spec.h"
#include "headmotion/alpha_sweep.h"
#include "headmotion/synth.h"
#include "headmotion/table.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::string usageErrorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const UsageError& e) {
        return e.what();
    }
    return "(no UsageError)";
}

// Checks one fold's cuts of a take: they tile [0, n) in order, one validation stretch that
// touches no test frame. Returns the test stretch ({0, 0} when the take only trains).
std::pair<Eigen::Index, Eigen::Index> checkTiling(const std::vector<FoldCut>& cuts, Eigen::Index n, const std::string& what) {
    Eigen::Index at = 0, trainFrames = 0, validFrames = 0;
    std::pair<Eigen::Index, Eigen::Index> test{0, 0}, valid{0, 0};
    int valids = 0, tests = 0;
    for (const FoldCut& c : cuts) {
        EXPECT_EQ(c.start, at) << what << ": the cuts leave a gap or overlap";
        EXPECT_GT(c.end, c.start) << what;
        at = c.end;
        if (c.split == kTest) test = {c.start, c.end}, ++tests;
        if (c.split == kValid) valid = {c.start, c.end}, validFrames += c.end - c.start, ++valids;
        if (c.split == kTrain) trainFrames += c.end - c.start;
    }
    EXPECT_EQ(at, n) << what << ": the cuts do not reach the end of the take";
    EXPECT_LE(tests, 1) << what;
    if (tests == 1 && cuts.size() == 1) return test;  // a take tested whole has nothing else
    EXPECT_EQ(valids, 1) << what << ": validation is one contiguous stretch";
    if (tests == 1) {
        EXPECT_NE(valid.second, test.first) << what << ": validation touches the test stretch";
        EXPECT_NE(valid.first, test.second) << what << ": validation touches the test stretch";
    }
    EXPECT_NEAR(double(validFrames), kKfoldValidFraction * double(trainFrames + validFrames), 1.0) << what;
    return test;
}

}  // namespace

TEST(Kfold, ParseSplit) {
    const SplitSpec s = parseSplit("kfold:6");
    EXPECT_EQ(s.kind, SplitSpec::Kind::Kfold);
    EXPECT_EQ(s.folds, 6);
    EXPECT_EQ(s.fold, 0);
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:1"); }), "--split kfold:1: the number of folds must be in 2..1000");
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:0"); }), "--split kfold:0: the number of folds must be in 2..1000");
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:2.5"); }), "--split kfold:2.5: '2.5' is not a whole number of folds (e.g. kfold:6)");
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:six"); }), "--split kfold:six: 'six' is not a whole number of folds (e.g. kfold:6)");
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:-3"); }), "--split kfold:-3: '-3' is not a whole number of folds (e.g. kfold:6)");
    EXPECT_EQ(usageErrorOf([] { parseSplit("kfold:"); }), "--split kfold:: '' is not a whole number of folds (e.g. kfold:6)");
    EXPECT_NO_THROW(validateSplit(s, 1));
}

// One take (or fewer takes than K): K contiguous folds in time, every frame tested exactly once.
TEST(Kfold, EveryFrameOfATakeIsTestedExactlyOnce) {
    for (const Eigen::Index n : {Eigen::Index(6883), Eigen::Index(1200), Eigen::Index(12345)})
        for (int K = 2; K <= 20; ++K) {
            if (n / K < 600) continue;
            for (const int takes : {1, K - 1}) {
                if (takes < 1) continue;
                std::vector<int> testedBy(std::size_t(n), 0);
                for (int f = 1; f <= K; ++f) {
                    const std::string what = "n " + std::to_string(n) + " kfold:" + std::to_string(K) + " fold " + std::to_string(f);
                    const auto t = checkTiling(foldCuts(K, f, 0, takes, n, 600, "a.wav"), n, what);
                    ASSERT_GT(t.second, t.first) << what << ": every take is tested in every fold";
                    EXPECT_NEAR(double(t.second - t.first), double(n) / K, 1.0) << what;
                    for (Eigen::Index i = t.first; i < t.second; ++i) ++testedBy[std::size_t(i)];
                }
                for (Eigen::Index i = 0; i < n; ++i) ASSERT_EQ(testedBy[std::size_t(i)], 1) << "frame " << i << " of " << n << ", K " << K;
            }
        }
}

// K takes or more: whole takes, round-robin; the training takes keep their last 15 % to validate.
TEST(Kfold, WithAsManyTakesAsFoldsWholeTakesAreAssignedRoundRobin) {
    const int K = 3, takes = 7;
    const Eigen::Index n[takes] = {1000, 2000, 1500, 800, 3000, 650, 900};
    for (int take = 0; take < takes; ++take) {
        int testedIn = 0;
        for (int f = 1; f <= K; ++f) {
            const auto cuts = foldCuts(K, f, take, takes, n[take], 600, "a.wav");
            const auto t = checkTiling(cuts, n[take], "take " + std::to_string(take) + " fold " + std::to_string(f));
            if (t.second > t.first) {
                ++testedIn;
                EXPECT_EQ(f, take % K + 1);
                EXPECT_EQ(cuts.size(), 1u) << "a test take is tested whole";
            } else {
                ASSERT_EQ(cuts.size(), 2u);
                EXPECT_EQ(cuts[1].split, kValid) << "validation at the end of a training take";
            }
        }
        EXPECT_EQ(testedIn, 1);
    }
}

TEST(Kfold, TooManyFoldsIsAnInputErrorNamingTheLargestK) {
    EXPECT_EQ(test::inputErrorOf([] { foldCuts(12, 1, 0, 1, 6883, 600, "take.wav"); }),
              "take.wav: kfold:12 cuts take 0 (6883 frames) into folds of 573 frames, fewer than two local-CCA windows (600 frames) "
              "that each fold's chance distribution needs: at most kfold:11 here");
    EXPECT_NO_THROW(foldCuts(11, 1, 0, 1, 6883, 600, "take.wav"));
    EXPECT_EQ(test::inputErrorOf([] { foldCuts(2, 2, 0, 1, 900, 600, "t.wav"); }),
              "t.wav: kfold:2 cuts take 0 (900 frames) into folds of 450 frames, fewer than two local-CCA windows (600 frames) "
              "that each fold's chance distribution needs: the take is too short for cross-validation");
    // Whole takes: any take too short to be tested alone, whichever fold is running.
    EXPECT_NE(test::inputErrorOf([] { foldCuts(2, 1, 3, 4, 500, 600, "s.wav"); }).find("s.wav: kfold:2 tests this take (take 3, 500 frames) whole"),
              std::string::npos);
}

namespace {

// One synthetic take of 30 s, made once per test process (seed 1 speaks from 0.4 to 29 s, so
// every fold's test and validation stretches hold speech).
struct OneTake {
    TempDir dir;
    TakeSpec take;
};
OneTake& oneTake() {
    static OneTake t;
    static const bool made = [] {
        SynthOptions o;
        o.minTakeSeconds = o.maxTakeSeconds = 30;
        const SynthReport r = synthCorpus(0.5, 1, t.dir.path() + "/corpus", o);
        t.take = {r.takes.front().wav, r.takes.front().bvh, r.takes.front().segments};
        return true;
    }();
    (void)made;
    return t;
}

const Table2Row* row2(const std::vector<Table2Row>& rows, const std::string& system, const std::string& split) {
    for (const Table2Row& r : rows)
        if (r.system == system && r.split == split && r.take < 0) return &r;
    return nullptr;
}

// Every frame of the take is in exactly one test piece, each piece labelled with its fold, and the
// pooled test CSVs hold each fold's own predictions.
void checkFolder(const std::string& dir, int K) {
    const ExperimentFolder f = openExperimentFolder(dir);
    EXPECT_FALSE(f.hasSplit(kTrain));
    EXPECT_FALSE(f.hasSplit(kValid));
    std::vector<int> folds;
    for (int k = 1; k <= K; ++k) folds.push_back(k);
    EXPECT_EQ(f.foldsIn(kTest), folds);
    const ExperimentFolder f1 = openExperimentFolder(foldFolder(dir, 1));
    const Eigen::Index n = f1.frames(kTrain) + f1.frames(kValid) + f1.frames(kTest);  // the whole take
    Eigen::Index at = 0;
    for (const ExperimentPiece& p : f.pieces) {
        EXPECT_EQ(p.take, 0);
        EXPECT_EQ(p.start, at) << "test pieces tile the take in time order, disjoint";
        at += p.frames;
        // The fold's own folder tested exactly this stretch.
        const ExperimentFolder fk = openExperimentFolder(foldFolder(dir, p.fold));
        int tests = 0;
        for (const ExperimentPiece& q : fk.pieces)
            if (q.split == kTest) {
                ++tests;
                EXPECT_EQ(q.start, p.start);
                EXPECT_EQ(q.frames, p.frames);
            }
        EXPECT_EQ(tests, 1);
        const std::vector<Eigen::Index> rows = f.rowsOfFold(kTest, p.fold);
        ASSERT_EQ(Eigen::Index(rows.size()), p.frames);
        const MotionTrack mine = f.prediction("cccae_pf", kTest), theirs = fk.prediction("cccae_pf", kTest);
        for (std::size_t i = 0; i < rows.size(); i += 97)
            EXPECT_EQ(mine.rotvec.col(rows[i]), theirs.rotvec.col(Eigen::Index(i))) << "fold " << p.fold << " row " << i;
    }
    EXPECT_EQ(at, n) << "every frame tested exactly once";
    EXPECT_EQ(f.truth(kTest).frames(), n);
    // Pooled windows are the folds' windows together, for every system and feature.
    const std::vector<Table2Row> t2 = f.table2();
    for (const std::string sys : {"mfcc", "ae", "cccae", "mfcc_pf", "ae_pf", "cccae_pf"}) {
        const Table2Row* pooled = row2(t2, sys, "test");
        ASSERT_NE(pooled, nullptr) << sys;
        int sum = 0;
        for (int k = 1; k <= K; ++k) {
            const Table2Row* r = row2(t2, sys, "fold" + std::to_string(k));
            ASSERT_NE(r, nullptr) << sys << " fold " << k;
            EXPECT_GT(r->windows, 0);
            sum += r->windows;
        }
        EXPECT_EQ(pooled->windows, sum) << sys;
        EXPECT_TRUE(std::isfinite(pooled->pValue)) << sys;
    }
    // A fold's rows are its own experiment's test rows (one take: one stretch per fold): the W
    // features, recomputed from the fold's saved AE and CCCAE, are the ones it scored.
    for (int k = 1; k <= K; ++k) {
        const ExperimentFolder fk = openExperimentFolder(foldFolder(dir, k));
        for (const Table2Row& own : fk.table2())
            if (own.split == "test" && own.take < 0) {
                const Table2Row* mine = row2(t2, own.system, "fold" + std::to_string(k));
                ASSERT_NE(mine, nullptr) << own.system;
                EXPECT_NEAR(mine->localCca, own.localCca, 1e-9) << own.system << " fold " << k;
                EXPECT_NEAR(mine->nmse, own.nmse, 1e-9) << own.system << " fold " << k;
                EXPECT_EQ(mine->windows, own.windows) << own.system << " fold " << k;
            }
        const TextTable a = readTextCsv(fk.paths.table1()), b = readTextCsv(f.paths.table1());
        int compared = 0;
        for (const auto& ra : a.rows)
            for (const auto& rb : b.rows)
                if (ra[1] == "test" && rb[1] == "fold" + std::to_string(k) && ra[0] == rb[0]) {
                    EXPECT_EQ(ra[2], rb[2]) << ra[0] << " fold " << k << ": local CCA";
                    EXPECT_EQ(ra[3], rb[3]) << ra[0] << " fold " << k << ": chance-corrected";
                    ++compared;
                }
        EXPECT_EQ(compared, 6) << "fold " << k;
    }
    const TextTable t1 = readTextCsv(f.paths.table1());
    int pooled1 = 0, fold1 = 0;
    for (const auto& r : t1.rows)
        if (r[0] == "w_cccae") (r[1] == "test" ? pooled1 : fold1) += std::stoi(r[std::size_t(t1.column("windows"))]);
    EXPECT_EQ(pooled1, fold1);
    EXPECT_GT(pooled1, 0);
}

}  // namespace

TEST(Kfold, Slow_SynthTakeEveryFrameTestedOnceAndTheSameSeedGivesTheSameTables) {
    OneTake& t = oneTake();
    TempDir out;
    ExperimentOptions o;
    o.takes = {t.take};
    o.split = parseSplit("kfold:3");
    o.config = quickConfig(test::smallConfig(1));
    o.outDir = out.file("a");
    std::vector<std::string> progress;
    o.progress = [&](const std::string& line) { progress.push_back(line); };
    const ExperimentResults r = runExperiment(o);
    checkFolder(out.file("a"), 3);
    bool saidFold = false;
    for (const auto& line : progress) saidFold |= line.rfind("fold 2/3: ", 0) == 0;
    EXPECT_TRUE(saidFold) << "progress lines say which fold is running";
    for (const std::string file : {"report.md", "figures/local_cca_test.png", "figures/table2_test.png", "chance.csv", "sd.csv",
                                   "folds/fold3/models/cccae.hmm", "folds/fold2/report.md"})
        EXPECT_TRUE(test::fileExists(out.file("a/" + file))) << file;
    EXPECT_FALSE(fs::exists(out.file("a/models"))) << "the pooled folder has no single model";
    EXPECT_NE(test::readFile(out.file("a/report.md")).find("| M_CCCAE | fold3 |"), std::string::npos);
    // The viewer's numbers (screenshot --print-metrics: the window's own code) are table2.csv's:
    // the pooled rows on the pooled folder, fold 2's on its folder, which the fold box opens.
    EXPECT_EQ(pooledFolderOf(foldFolder(out.file("a"), 2)), fs::path(out.file("a")).lexically_normal().string());
    EXPECT_EQ(pooledFolderOf(out.file("a")), "");
    const std::vector<Table2Row> t2 = openExperimentFolder(out.file("a")).table2();
    for (const auto& [dir, split] : std::vector<std::pair<std::string, std::string>>{{out.file("a"), "test"}, {foldFolder(out.file("a"), 2), "fold2"}}) {
        const auto shown = test::runCli("screenshot --experiment " + dir + " --split test --print-metrics");
        if (shown.exitCode != 0 && shown.err.find("unknown command") != std::string::npos) break;  // built without the renderer
        ASSERT_EQ(shown.exitCode, 0) << shown.err;
        const TextTable m = parseTextCsv(shown.out, "print-metrics");
        int seen = 0;
        for (const auto& row : m.rows) {
            const Table2Row* want = row2(t2, row[std::size_t(m.column("system"))], split);
            ASSERT_NE(want, nullptr) << row[0];
            EXPECT_NEAR(std::stod(row[std::size_t(m.column("local_cca"))]), want->localCca, 1e-9) << dir << " " << row[0];
            EXPECT_NEAR(std::stod(row[std::size_t(m.column("nmse"))]), want->nmse, 1e-9) << dir << " " << row[0];
            ++seen;
        }
        EXPECT_EQ(seen, 6) << shown.out;
    }
    // Under another local-CCA fit the pooled numbers are the pooled run's under it
    // (local_cca_fits.csv); under 'train' each fold's pair comes from its own train split,
    // which the pooled folder reads from folds/fold<k>.
    const TextTable fits = readTextCsv(out.file("a/local_cca_fits.csv"));
    for (const std::string fit : {"window", "train"}) {
        const auto shown = test::runCli("screenshot --experiment " + out.file("a") + " --split test --print-metrics --local-cca-fit " + fit);
        if (shown.exitCode != 0 && shown.err.find("unknown command") != std::string::npos) break;  // built without the renderer
        ASSERT_EQ(shown.exitCode, 0) << shown.err;
        const TextTable m = parseTextCsv(shown.out, "print-metrics");
        int seen = 0;
        for (const auto& row : m.rows) {
            EXPECT_EQ(row[std::size_t(m.column("local_cca_fit"))], fit);
            for (const auto& f : fits.rows)
                if (f[std::size_t(fits.column("fit"))] == fit && f[std::size_t(fits.column("system"))] == row[0] &&
                    f[std::size_t(fits.column("split"))] == "test") {
                    for (const std::string column : {"local_cca", "ci_low", "ci_high"})
                        EXPECT_NEAR(std::stod(row[std::size_t(m.column(column))]), std::stod(f[std::size_t(fits.column(column))]), 1e-9)
                            << fit << " " << row[0] << " " << column;
                    ++seen;
                }
        }
        EXPECT_EQ(seen, 6) << fit << ": " << shown.out;
    }
    // The alpha sweep needs one model: it names the fold folders instead.
    EXPECT_NE(test::inputErrorOf([&] { AlphaSweep s(openExperimentFolder(out.file("a")), 1); }).find("folds/fold<k>"), std::string::npos);
    // The same seed again: the same tables, byte for byte.
    o.outDir = out.file("b");
    o.progress = nullptr;
    runExperiment(o);
    for (const std::string file : {"table1.csv", "table2.csv", "chance.csv", "sd.csv", "groundtruth_test.csv", "predictions/cccae_test.csv"})
        EXPECT_EQ(test::readFile(out.file("a/" + file)), test::readFile(out.file("b/" + file))) << file;
    for (const auto& e : fs::directory_iterator(out.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    (void)r;
}

// Two takes: under kfold:3 (fewer takes than folds) each fold tests a stretch of both, and the
// pooled split gets a row per take; under kfold:2 whole takes go to the folds round-robin.
TEST(Kfold, Slow_TwoTakesCutInTimeOrAssignedWhole) {
    static TempDir corpus;
    SynthOptions so;
    so.minTakeSeconds = so.maxTakeSeconds = 30;
    const SynthReport rep = synthCorpus(1.0, 1, corpus.path() + "/corpus", so);
    ASSERT_EQ(rep.takes.size(), 2u);
    TempDir out;
    ExperimentOptions o;
    for (const auto& t : rep.takes) o.takes.push_back({t.wav, t.bvh, t.segments});
    o.config = quickConfig(test::smallConfig(1));
    for (const int K : {3, 2}) {
        o.split = parseSplit("kfold:" + std::to_string(K));
        o.outDir = out.file("k" + std::to_string(K));
        runExperiment(o);
        const ExperimentFolder f = openExperimentFolder(o.outDir);
        ASSERT_EQ(f.pieces.size(), K == 3 ? 6u : 2u);
        // Each take is tiled by its test pieces, in time order, take by take.
        for (int take = 0; take < 2; ++take) {
            Eigen::Index at = 0;
            std::vector<int> folds;
            for (const ExperimentPiece& p : f.pieces)
                if (p.take == take) {
                    EXPECT_EQ(p.start, at);
                    at += p.frames;
                    folds.push_back(p.fold);
                }
            const ExperimentFolder f1 = openExperimentFolder(foldFolder(o.outDir, 1));
            Eigen::Index n = 0;
            for (const ExperimentPiece& p : f1.pieces)
                if (p.take == take) n += p.frames;
            EXPECT_EQ(at, n) << "take " << take << " under kfold:" << K;
            if (K == 3) EXPECT_EQ(folds, (std::vector<int>{1, 2, 3}));
            else EXPECT_EQ(folds, (std::vector<int>{take + 1})) << "round-robin: take i in fold i mod K + 1";
        }
        const std::vector<Table2Row> t2 = f.table2();
        int perTake = 0, pooledWindows = 0, foldWindows = 0, takeWindows = 0;
        for (const Table2Row& r : t2) {
            if (r.system != "cccae") continue;
            if (r.split == "test" && r.take >= 0) ++perTake, takeWindows += r.windows;
            if (r.split == "test" && r.take < 0) pooledWindows = r.windows;
            if (r.split.rfind("fold", 0) == 0) foldWindows += r.windows;
        }
        EXPECT_EQ(perTake, 2);
        EXPECT_EQ(pooledWindows, foldWindows);
        EXPECT_EQ(pooledWindows, takeWindows);
    }
}

// Too many folds for the take: one line, exit 2, nothing written; a K that is not a number of
// folds is a usage error (exit 1) like every malformed --split.
TEST(Kfold, CliTooManyFoldsExitsTwoWithOneLineAndWritesNothing) {
    OneTake& t = oneTake();
    TempDir out;
    const std::string take = " --take " + test::shellQuote(t.take.audio + ":" + t.take.motion);
    auto r = test::runCli("experiment" + take + " --split kfold:6 --quick --threads 2 --out " + out.file("x/e"));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("kfold:6 cuts take 0 (3000 frames) into folds of 500 frames"), std::string::npos) << r.err;
    // Progress lines come first (stderr is not a terminal here); the error is one line of its own.
    std::vector<std::string> errors;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);)
        if (line.rfind("error: ", 0) == 0) errors.push_back(line);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find("at most kfold:5 here"), std::string::npos) << "the whole message on the error's line: " << r.err;
    EXPECT_FALSE(fs::exists(out.file("x"))) << "nothing written, not even the parent folder";
    r = test::runCli("experiment" + take + " --split kfold:1 --quick --out " + out.file("y"));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.err, "--split kfold:1: the number of folds must be in 2..1000\n");
    EXPECT_FALSE(fs::exists(out.file("y")));
    if (test::realTakeWav().empty()) return;
    r = test::runCli("experiment --take " + test::shellQuote(test::realTakeWav() + ":" + test::realTakeBvh()) +
                     " --split kfold:12 --quick --out " + out.file("z"));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("kfold:12 cuts take 0 (6883 frames) into folds of 573 frames"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("at most kfold:11 here"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out.file("z")));
}

// The real take under kfold:6: every frame tested exactly once; the pooled windows are the folds'
// (six folds of about 2 windows each: some windows hold too few speaking frames and are skipped),
// several times the 2-3 that the default time split's test stretch holds.
TEST(Kfold, Slow_RealTakeSixFolds) {
    if (test::realTakeWav().empty()) GTEST_SKIP() << "no ../shared data";
    TempDir out;
    ExperimentOptions o;
    o.takes = {{test::realTakeWav(), test::realTakeBvh(), ""}};
    o.split = parseSplit("kfold:6");
    o.config = quickConfig(test::smallConfig(1));
    o.outDir = out.file("real");
    runExperiment(o);
    checkFolder(out.file("real"), 6);
    const ExperimentFolder f = openExperimentFolder(out.file("real"));
    const std::vector<Table2Row> t2 = f.table2();
    const Table2Row* pooled = row2(t2, "cccae", "test");
    const Table2Row* one = row2(t2, "cccae", "fold1");
    ASSERT_TRUE(pooled && one);
    EXPECT_EQ(f.frames(kTest), 6883);
    int folds = 0;
    for (int k = 1; k <= 6; ++k) folds += row2(t2, "cccae", "fold" + std::to_string(k))->windows;
    EXPECT_EQ(pooled->windows, folds);
    EXPECT_GE(one->windows, 1);
    // The windows of time:0.7,0.15,0.15's test stretch (the last 15 %), with the same mask.
    const MotionTrack truth = f.truth(kTest);
    const Eigen::Index from = std::llround(0.85 * 6883);
    const Eigen::MatrixXd last = truth.rotvec.rightCols(6883 - from);
    const FrameMask mask(truth.speaking.begin() + from, truth.speaking.end());
    const int timeSplit = int(localCcaSummary(last, last, mask, f.config.metrics).windowScores.size());
    EXPECT_GE(timeSplit, 1);
    EXPECT_GE(pooled->windows, 4 * timeSplit) << "pooled " << pooled->windows << ", time split " << timeSplit;
}
