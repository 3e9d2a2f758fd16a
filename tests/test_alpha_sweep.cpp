// The alpha sweep (alpha_sweep.h) on a real tiny experiment: retraining at the experiment's own alpha
// reproduces its predictions and table2 rows, an alpha's result does not depend on the order of
// the alphas visited, saved results are loaded and not trained again, a folder without
// models/pretrained.hmm recomputes it, cancel leaves nothing behind, and `headmotion
// alpha-sweep` writes its CSV and figure and rejects a malformed --alpha (exit 1) and a bad
// folder (exit 2) with one line.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/experiment.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/models.h"
#include "headmotion/alpha_sweep.h"
#include "headmotion/synth.h"
#include "headmotion/table.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;
namespace fs = std::filesystem;

namespace {

// One experiment per test process on a 70-second synthetic corpus of two takes, each cut in
// time, so every split holds two takes (per-take rows); removed at exit. tinyOptions() makes
// only the corpus and returns what makes the experiment.
struct Tiny {
    TempDir dir;
    std::string experiment;
    ExperimentOptions options;
};

Tiny& tinyCorpus() {
    static Tiny t;
    static const bool made = [] {
        SynthOptions so;
        so.minTakeSeconds = 34;
        so.maxTakeSeconds = 36;
        const SynthReport corpus = synthCorpus(70.0 / 60.0, 5, t.dir.file("corpus"), so);
        for (const auto& take : corpus.takes) t.options.takes.push_back({take.wav, take.bvh, take.segments});
        t.options.split = parseSplit("time:0.6,0.2,0.2");
        t.options.config = test::tinyConfig();
        t.options.outDir = t.dir.file("experiment");
        return true;
    }();
    (void)made;
    return t;
}

ExperimentOptions tinyOptions() { return tinyCorpus().options; }

const Tiny& tiny() {
    Tiny& t = tinyCorpus();
    static const bool made = [&t] {
        runExperiment(t.options);
        t.experiment = t.options.outDir;
        return true;
    }();
    (void)made;
    return t;
}

// A copy of the tiny experiment to work on (each test changes its own).
std::string copyOfTiny(const TempDir& into, const std::string& name = "exp") {
    const std::string to = into.file(name);
    fs::copy(tiny().experiment, to, fs::copy_options::recursive);
    return to;
}

// Every file below `dir` with its bytes and modification time.
std::map<std::string, std::pair<std::string, fs::file_time_type>> snapshot(const std::string& dir) {
    std::map<std::string, std::pair<std::string, fs::file_time_type>> s;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) s[fs::relative(e.path(), dir).string()] = {readFile(e.path().string()), e.last_write_time()};
        else s[fs::relative(e.path(), dir).string() + "/"] = {};
    return s;
}

bool oneLine(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

}  // namespace

TEST(AlphaSweep, RetrainingAtTheExperimentsAlphaReproducesItsPredictionsAndTable2) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    ASSERT_TRUE(fileExists(dir + "/models/pretrained.hmm")) << "the experiment saves the pre-trained autoencoder";
    const ExperimentFolder folder = openExperimentFolder(dir);
    AlphaSweep sweep(folder);
    EXPECT_EQ(sweep.threads(), 2) << "the experiment's own thread count by default";
    EXPECT_NE(sweep.startsFrom().find("models/pretrained.hmm"), std::string::npos) << sweep.startsFrom();
    const AlphaResult* r = sweep.result(1.0);
    ASSERT_NE(r, nullptr);
    EXPECT_FALSE(r->saved);
    for (int s = 0; s < kSplitCount; ++s)
        for (const std::string system : {"cccae", "cccae_pf"}) {
            const Eigen::MatrixXf saved = folder.prediction(system, s).rotvec.cast<float>();
            ASSERT_EQ(r->predictions[s].at(system).cols(), saved.cols()) << system << " " << splitName(s);
            EXPECT_TRUE(r->predictions[s].at(system) == saved) << system << " " << splitName(s) << ": not bit for bit";
            const std::string file = "/predictions/" + system + "_" + splitName(s) + ".csv";
            EXPECT_EQ(readFile(dir + "/alpha/1" + file), readFile(dir + file)) << file;
        }
    int rows = 0;
    for (const Table2Row& t : folder.table2()) {
        if (t.system != "cccae" && t.system != "cccae_pf") continue;
        const Table2Row* m = r->score(t.system, splitIndex(t.split), t.take);
        ASSERT_NE(m, nullptr) << t.system << " " << t.split << " take " << t.take;
        EXPECT_NEAR(m->nmse, t.nmse, 1e-9);
        EXPECT_NEAR(m->localCca, t.localCca, 1e-9);
        EXPECT_NEAR(m->low, t.low, 1e-9);
        EXPECT_NEAR(m->high, t.high, 1e-9);
        EXPECT_NEAR(m->globalCca, t.globalCca, 1e-9);
        EXPECT_EQ(m->windows, t.windows);
        ++rows;
    }
    EXPECT_EQ(rows, 2 * 3 * 3) << "two systems, three splits, pooled and two takes each";
    EXPECT_EQ(r->scores.size(), std::size_t(rows));
}

// With a CCA context (cca_context.h) the experiment saves the CCCAE's filter, config.json the K,
// and the sweep retrains with that K: at the experiment's alpha, bit for bit its predictions.
TEST(AlphaSweep, WithACcaContextTheSweepRetrainsTheSameFilteredCccae) {
    TempDir work;
    ExperimentOptions o = tinyOptions();
    o.config.cccae.ccaContext = 4;
    o.outDir = work.file("context");
    runExperiment(o);
    const ExperimentFolder folder = openExperimentFolder(o.outDir);
    EXPECT_EQ(folder.config.cccae.ccaContext, 4);
    const ModelSet models = loadModels(o.outDir + "/models");
    ASSERT_EQ(models.embedders.at("cccae").ccaFilter.layers.size(), 1u);
    EXPECT_EQ(models.embedders.at("cccae").ccaFilter.layers[0].weight.cols(), 9);
    EXPECT_TRUE(models.embedders.at("ae").ccaFilter.layers.empty()) << "the AE has no CCA term to filter";
    AlphaSweep sweep(folder);
    const AlphaResult* r = sweep.result(1.0);
    ASSERT_NE(r, nullptr);
    for (int s = 0; s < kSplitCount; ++s) {
        const Eigen::MatrixXf saved = folder.prediction("cccae", s).rotvec.cast<float>();
        EXPECT_TRUE(r->predictions[s].at("cccae") == saved) << splitName(s) << ": not bit for bit";
    }
    EXPECT_NE(readFile(o.outDir + "/report.md").find("cca_context: K = 4 frames (as given)"), std::string::npos);
}

TEST(AlphaSweep, TheResultAtAnAlphaDoesNotDependOnTheAlphasVisitedBefore) {
    TempDir work;
    const std::string a = copyOfTiny(work, "a"), b = copyOfTiny(work, "b");
    AlphaSweep first(openExperimentFolder(a)), second(openExperimentFolder(b));
    const auto both = first.run({2.0, 0.5});
    ASSERT_EQ(both.size(), 2u);
    const AlphaResult* alone = second.result(0.5);
    ASSERT_NE(alone, nullptr);
    for (int s = 0; s < kSplitCount; ++s)
        for (const std::string system : {"cccae", "cccae_pf"}) {
            EXPECT_TRUE(both[1]->predictions[s].at(system) == alone->predictions[s].at(system)) << system << " " << splitName(s);
            EXPECT_FALSE(both[0]->predictions[s].at(system) == alone->predictions[s].at(system)) << "alpha 2 and 0.5 gave the same";
        }
    for (const std::string f : {"models/cccae.hmm", "models/regression_cccae.hmm", "predictions/cccae_test.csv", "predictions/cccae_pf_valid.csv",
                                "table2.csv"})
        EXPECT_EQ(readFile(a + "/alpha/0.5/" + f), readFile(b + "/alpha/0.5/" + f)) << f;
    // 0.5004 is 0.5 (to the thousandth): the same result, found, not trained.
    EXPECT_EQ(second.result(0.5004), alone);
}

TEST(AlphaSweep, SavedResultsAreLoadedWhenOpenedAgainNotTrained) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    int snapshots = 0;
    Eigen::Index shownColumns = -1;
    const AlphaResult* trained = nullptr;
    std::map<std::string, Eigen::MatrixXf> test;
    {
        AlphaSweep sweep(openExperimentFolder(dir));
        AlphaSweepHooks h;
        h.onEpoch = [&](const nn::EpochReport& r, const CccaeState& state) {
            if (state.stage != "regression" || r.modelName != "M_cccae") return;
            ++snapshots;
            shownColumns = sweep.predict(state, kTest, 1).at("cccae_pf").cols();
        };
        trained = sweep.result(0.25, h);
        ASSERT_NE(trained, nullptr);
        test = trained->predictions[kTest];
        EXPECT_GE(snapshots, 1) << "no snapshot in the regression stage";
        EXPECT_EQ(shownColumns, Eigen::Index(sweep.rowsOf(kTest, 1).size())) << "a snapshot shows the rows of the take asked for";
    }
    const auto before = snapshot(dir + "/alpha/0.25");
    EXPECT_TRUE(before.count("alpha.json") && before.count("table2.csv") && before.count("models/cccae.hmm") &&
                before.count("predictions/cccae_test.csv"));
    AlphaSweep again(openExperimentFolder(dir));
    const AlphaResult* found = again.find(0.25);
    ASSERT_NE(found, nullptr);
    EXPECT_TRUE(found->saved);
    int epochs = 0;
    AlphaSweepHooks count;
    count.onEpoch = [&](const nn::EpochReport&, const CccaeState&) { ++epochs; };
    EXPECT_EQ(again.result(0.25, count), found);
    EXPECT_EQ(epochs, 0) << "a saved alpha was trained again";
    EXPECT_TRUE(found->predictions[kTest].at("cccae") == test.at("cccae"));
    EXPECT_TRUE(found->predictions[kTest].at("cccae_pf") == test.at("cccae_pf"));
    EXPECT_EQ(snapshot(dir + "/alpha/0.25"), before) << "the saved folder changed";
    // The sweep's table: a row per system, split and take (pooled: empty take).
    again.writeSweep();
    const std::string csv = readFile(dir + "/alpha_sweep.csv");
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "alpha,system,split,take,nmse,local_cca,ci_low,ci_high,local_cca_fit");
    EXPECT_NE(csv.find("\n0.25,cccae_pf,test,,"), std::string::npos) << csv;
    EXPECT_NE(csv.find("\n0.25,cccae,train,1,"), std::string::npos) << csv;
    EXPECT_TRUE(fileExists(dir + "/figures/alpha_sweep.png"));
}

TEST(AlphaSweep, AResultTrainedWithAnotherSeedOrConfigIsTrainedAgainNotReused) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    Eigen::MatrixXf first;
    {
        AlphaSweep sweep(openExperimentFolder(dir));
        const AlphaResult* r = sweep.result(0.25);
        ASSERT_NE(r, nullptr);
        first = r->predictions[kTest].at("cccae");
    }
    const std::string info = dir + "/alpha/0.25/alpha.json";
    const nlohmann::json saved = nlohmann::json::parse(readFile(info));
    ASSERT_TRUE(saved.contains("config") && saved.contains("seed")) << saved.dump();
    EXPECT_FALSE(saved["config"].contains("threads")) << "results do not depend on the thread count";
    auto tampered = [&](const std::function<void(nlohmann::json&)>& change) {
        nlohmann::json j = saved;
        change(j);
        writeFile(info, j.dump(2));
    };
    const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> cases = {
        {"another seed", [](nlohmann::json& j) { j["seed"] = j["seed"].get<uint64_t>() + 1; }},
        {"another config", [](nlohmann::json& j) { j["config"]["cccae"]["cca_reg"] = 0.125; }},
        {"no record", [](nlohmann::json& j) { j.erase("config"); }},
    };
    for (const auto& [what, change] : cases) {
        tampered(change);
        AlphaSweep again(openExperimentFolder(dir));
        EXPECT_EQ(again.find(0.25), nullptr) << what << ": a result trained otherwise was found";
        int epochs = 0;
        std::string log;
        AlphaSweepHooks h;
        h.onEpoch = [&](const nn::EpochReport&, const CccaeState&) { ++epochs; };
        h.onLog = [&](const std::string& line) { log += line + "\n"; };
        const AlphaResult* r = again.result(0.25, h);
        ASSERT_NE(r, nullptr) << what;
        EXPECT_GT(epochs, 0) << what << ": not trained again";
        EXPECT_NE(log.find("not reused"), std::string::npos) << what << ": " << log;
        EXPECT_TRUE(r->predictions[kTest].at("cccae") == first) << what;
        const nlohmann::json now = nlohmann::json::parse(readFile(info));
        EXPECT_TRUE(now["seed"] == saved["seed"] && now["config"] == saved["config"]) << what << ": the folder was not replaced";
        for (const auto& e : fs::directory_iterator(dir + "/alpha"))
            EXPECT_NE(e.path().filename().string()[0], '.') << what << ": left " << e.path();
    }
    // The thread count is not part of the record: a result is found at any.
    AlphaSweep other(openExperimentFolder(dir), 1);
    EXPECT_NE(other.find(0.25), nullptr);
}

TEST(AlphaSweep, AFolderWithoutThePretrainedAutoencoderRecomputesItTheSame) {
    TempDir work;
    const std::string with = copyOfTiny(work, "with"), without = copyOfTiny(work, "without");
    fs::remove(without + "/models/pretrained.hmm");
    fs::remove(without + "/models/pretrained.npz");
    AlphaSweep a(openExperimentFolder(with)), b(openExperimentFolder(without));
    EXPECT_NE(b.startsFrom().find("recomputed from seed"), std::string::npos) << b.startsFrom();
    const AlphaResult *ra = a.result(0.5), *rb = b.result(0.5);
    ASSERT_TRUE(ra && rb);
    EXPECT_TRUE(ra->predictions[kTest].at("cccae") == rb->predictions[kTest].at("cccae"));
    EXPECT_FALSE(fileExists(without + "/models/pretrained.hmm")) << "models/ was changed";
}

TEST(AlphaSweep, CancelLeavesNoAlphaFolderBehind) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    AlphaSweep sweep(openExperimentFolder(dir));
    std::atomic<bool> cancel{false};
    AlphaSweepHooks h;
    h.cancel = &cancel;
    h.onEpoch = [&](const nn::EpochReport&, const CccaeState&) { cancel = true; };
    EXPECT_EQ(sweep.result(3.0, h), nullptr);
    EXPECT_EQ(sweep.find(3.0), nullptr);
    EXPECT_FALSE(fs::exists(dir + "/alpha/3"));
    if (fs::exists(dir + "/alpha")) {
        EXPECT_TRUE(fs::is_empty(dir + "/alpha")) << "a temporary folder was left";
    }
}

// The sweep runs in the run shell over the experiment folder (Staging::Keep): a sweep that fails
// or is cancelled midway leaves what was there before byte for byte (alpha_sweep.csv, its figure
// and log, every earlier alpha folder), keeps the alphas it finished, and leaves no staged folder.
TEST(AlphaSweep, Slow_AFailedOrCancelledSweepLeavesEarlierResultsAsTheyWere) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    {
        AlphaSweep first(openExperimentFolder(dir));
        ASSERT_EQ(first.run({0.25}, {}, true).size(), 1u);
    }
    for (const std::string f : {"alpha/0.25/alpha.json", "alpha_sweep.csv", "figures/alpha_sweep.png", "alpha_sweep_log.txt"})
        ASSERT_TRUE(fileExists(dir + "/" + f)) << f;
    const auto before = snapshot(dir);
    auto noStagedFolder = [&](const std::string& what) {
        for (const std::string& in : {work.path(), dir})
            for (const auto& e : fs::directory_iterator(in))
                EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << what << ": left " << e.path();
    };

    AlphaSweep sweep(openExperimentFolder(dir));
    std::atomic<bool> cancel{false};
    AlphaSweepHooks cancelling;
    cancelling.cancel = &cancel;
    cancelling.onEpoch = [&](const nn::EpochReport&, const CccaeState&) { cancel = true; };
    const auto done = sweep.run({0.25, 3.0}, cancelling, true);
    ASSERT_EQ(done.size(), 1u) << "the saved 0.25, then the cancel";
    EXPECT_EQ(snapshot(dir), before) << "a cancelled sweep changed the folder";
    noStagedFolder("cancelled");

    EXPECT_THROW(sweep.run({0.25, 101.0}, {}, true), InputError);
    EXPECT_EQ(snapshot(dir), before) << "a sweep with a bad alpha changed the folder";

    // A failure in the second alpha's training: the first (0.5) is in place, nothing else changed.
    AlphaSweepHooks failing;
    failing.onEpoch = [&](const nn::EpochReport&, const CccaeState& state) {
        if (state.alpha == 3.0) throw std::runtime_error("planted failure");
    };
    EXPECT_THROW(sweep.run({0.5, 3.0}, failing, true), std::runtime_error);
    auto after = snapshot(dir);
    EXPECT_TRUE(after.count("alpha/0.5/alpha.json") && after.count("alpha/0.5/predictions/cccae_test.csv")) << "the finished alpha is kept";
    EXPECT_FALSE(after.count("alpha/3/"));
    for (auto it = after.begin(); it != after.end();)
        it = it->first.rfind("alpha/0.5", 0) == 0 ? after.erase(it) : std::next(it);
    EXPECT_EQ(after, before) << "a failed sweep changed what was there before";
    noStagedFolder("failed");
}

TEST(AlphaSweep, AlphaListsAreNumbersFrom0To100) {
    EXPECT_EQ(parseAlphaList("0, 0.25,1,1.0004,4"), (std::vector<double>{0, 0.25, 1, 4}));
    EXPECT_NE(inputErrorOf([] { parseAlphaList("0.5,abc"); }).find("--alpha:item 2: 'abc' is not a number"), std::string::npos);
    EXPECT_NE(inputErrorOf([] { parseAlphaList("101"); }).find("outside 0-100"), std::string::npos);
    EXPECT_NE(inputErrorOf([] { parseAlphaList("-1"); }).find("outside 0-100"), std::string::npos);
    EXPECT_NE(inputErrorOf([] { parseAlphaList("1,,2"); }).find("item 2"), std::string::npos);
    EXPECT_NE(inputErrorOf([] { parseAlphaList("nan"); }).find("not a number"), std::string::npos);
}

TEST(AlphaSweepCli, WritesTheSweepTableAndFigureWithProgress) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    const auto r = runCli("alpha-sweep --experiment " + shellQuote(dir) + " --alpha 1,0.5");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("left"), std::string::npos) << "no time left in the progress: " << r.err;
    EXPECT_NE(r.out.find("alpha 0.5"), std::string::npos) << r.out;
    const TextTable t = readTextCsv(dir + "/alpha_sweep.csv");
    EXPECT_EQ(t.columns,
              (std::vector<std::string>{"alpha", "system", "split", "take", "nmse", "local_cca", "ci_low", "ci_high", "local_cca_fit"}));
    EXPECT_EQ(t.rows.size(), 2u * 2 * 3 * 3) << "alphas × systems × splits × (pooled + 2 takes)";
    ASSERT_FALSE(t.rows.empty());
    EXPECT_EQ(t.rows.front()[0], "0.5") << "by alpha";
    const ExperimentFolder folder = openExperimentFolder(dir);
    for (const auto& row : t.rows) EXPECT_EQ(row[8], localCcaFitName(folder.config.metrics.fit)) << "the definition of every row";
    for (const Table2Row& x : folder.table2())
        if (x.system == "cccae" && x.split == "test" && x.take < 0)
            for (const auto& row : t.rows)
                if (row[0] == "1" && row[1] == "cccae" && row[2] == "test" && row[3].empty()) {
                    EXPECT_NEAR(std::stod(row[5]), x.localCca, 1e-9);
                    EXPECT_NEAR(std::stod(row[4]), x.nmse, 1e-9);
                }
    EXPECT_EQ(readFile(dir + "/figures/alpha_sweep.png").substr(1, 3), "PNG");
    EXPECT_EQ(readFile(dir + "/figures/alpha_sweep.pdf").substr(0, 5), "%PDF-");
    EXPECT_NE(readFile(dir + "/figures/alpha_sweep.svg").find("<svg"), std::string::npos);
    if (const char* keep = std::getenv("HEADMOTION_PLOT_DIR"))  // for a person to look at
        std::filesystem::copy_file(dir + "/figures/alpha_sweep.png", std::string(keep) + "/alpha_sweep.png",
                                   std::filesystem::copy_options::overwrite_existing);
    // Again: both are saved, nothing is trained, the table is the same.
    const std::string before = readFile(dir + "/alpha_sweep.csv");
    const auto again = runCli("alpha-sweep --experiment " + shellQuote(dir) + " --alpha 0.5,1");
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_EQ(again.err.find(" epoch 1/"), std::string::npos) << "trained again: " << again.err;
    EXPECT_EQ(readFile(dir + "/alpha_sweep.csv"), before);
}

// The models do not depend on the local-CCA fit: a saved alpha asked for under another fit is
// loaded, not trained, its folder left as it is, and its rows rescored under that fit. At the
// experiment's own alpha (its predictions, bit for bit) they are the experiment's own pooled
// scores under each fit: local_cca_fits.csv.
TEST(AlphaSweepCli, Slow_AnotherLocalCcaFitRescoresASavedAlphaWithoutTrainingIt) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    const std::string q = shellQuote(dir);
    const ExperimentFolder folder = openExperimentFolder(dir);
    ASSERT_EQ(folder.config.metrics.fit, LocalCcaFit::kSequence);
    const std::string own = alphaText(folder.config.cccae.alpha);
    const auto first = runCli("alpha-sweep --experiment " + q + " --alpha " + own);
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const auto saved = snapshot(dir + "/alpha");
    const TextTable fits = readTextCsv(dir + "/local_cca_fits.csv");
    ASSERT_EQ(fits.columns.front(), "fit");
    const TextTable sequence = readTextCsv(dir + "/alpha_sweep.csv");
    for (const std::string fit : {"window", "train", "sequence"}) {
        const auto r = runCli("alpha-sweep --experiment " + q + " --alpha " + own + " --local-cca-fit " + fit);
        ASSERT_EQ(r.exitCode, 0) << fit << ": " << r.err;
        EXPECT_NE(r.err.find("(not trained again)"), std::string::npos) << fit << ": " << r.err;
        EXPECT_EQ(r.err.find(" epoch 1/"), std::string::npos) << fit << ": trained again: " << r.err;
        EXPECT_EQ(r.err.find("rescored under '" + fit + "'") != std::string::npos, fit != "sequence") << fit << ": " << r.err;
        EXPECT_NE(r.out.find("local CCA (" + fit + ")"), std::string::npos) << r.out;
        EXPECT_EQ(snapshot(dir + "/alpha"), saved) << fit << ": the saved alpha changed";
        const TextTable t = readTextCsv(dir + "/alpha_sweep.csv");
        ASSERT_EQ(t.rows.size(), 2u * 3 * 3) << fit;
        int matched = 0;
        for (const auto& row : t.rows) {
            EXPECT_EQ(row[8], fit);
            if (!row[3].empty()) continue;  // local_cca_fits.csv holds the pooled rows
            for (const auto& f : fits.rows)
                if (f[0] == fit && f[1] == row[1] && f[2] == row[2]) {
                    EXPECT_NEAR(std::stod(row[5]), std::stod(f[3]), 1e-9) << fit << " " << row[1] << " " << row[2];
                    EXPECT_NEAR(std::stod(row[6]), std::stod(f[4]), 1e-9) << fit << " " << row[1] << " " << row[2];
                    EXPECT_NEAR(std::stod(row[7]), std::stod(f[5]), 1e-9) << fit << " " << row[1] << " " << row[2];
                    ++matched;
                }
        }
        EXPECT_EQ(matched, 2 * 3) << fit << ": two systems, three splits";
        int differs = 0;
        for (std::size_t i = 0; i < t.rows.size(); ++i) differs += t.rows[i][5] != sequence.rows[i][5];
        EXPECT_EQ(differs > 0, fit != "sequence") << fit << ": local CCA the same as under 'sequence'";
    }
    // The API says the same: found as saved, scored under the fit asked for.
    AlphaSweep window(openExperimentFolder(dir), 0, {}, LocalCcaFit::kWindow);
    EXPECT_EQ(window.metrics().fit, LocalCcaFit::kWindow);
    const AlphaResult* r = window.find(folder.config.cccae.alpha);
    ASSERT_NE(r, nullptr);
    EXPECT_TRUE(r->saved);
    const std::vector<Table2Row> rescored = window.score(r->predictions);
    ASSERT_EQ(rescored.size(), r->scores.size());
    for (std::size_t i = 0; i < rescored.size(); ++i) EXPECT_EQ(rescored[i].localCca, r->scores[i].localCca) << i;
}

// A saved alpha rescored under another fit gives what a fresh sweep under that fit writes,
// byte for byte, and the fresh sweep's models and predictions are the saved ones.
TEST(AlphaSweepCli, Slow_ARescoredAlphaIsWhatAFreshSweepAtThatFitWrites) {
    TempDir work;
    const std::string rescored = copyOfTiny(work, "rescored"), fresh = copyOfTiny(work, "fresh");
    const auto first = runCli("alpha-sweep --experiment " + shellQuote(rescored) + " --alpha 0.5");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const auto again = runCli("alpha-sweep --experiment " + shellQuote(rescored) + " --alpha 0.5 --local-cca-fit window");
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_NE(again.err.find("(not trained again)"), std::string::npos) << again.err;
    const auto direct = runCli("alpha-sweep --experiment " + shellQuote(fresh) + " --alpha 0.5 --local-cca-fit window");
    ASSERT_EQ(direct.exitCode, 0) << direct.err;
    EXPECT_NE(direct.err.find(" epoch 1/"), std::string::npos) << "not trained: " << direct.err;
    EXPECT_EQ(readFile(rescored + "/alpha_sweep.csv"), readFile(fresh + "/alpha_sweep.csv"));
    int files = 0;
    for (const auto& e : fs::recursive_directory_iterator(fresh + "/alpha/0.5")) {
        const std::string rel = fs::relative(e.path(), fresh).string();
        if (!e.is_regular_file() || rel.find("/models/") == std::string::npos && rel.find("/predictions/") == std::string::npos) continue;
        EXPECT_EQ(readFile(rescored + "/" + rel), readFile(fresh + "/" + rel)) << rel;
        ++files;
    }
    EXPECT_GE(files, 8) << "models and predictions";
}

TEST(AlphaSweepCli, BadInputIsOneLineExit2AndChangesNothing) {
    TempDir work;
    const std::string dir = copyOfTiny(work);
    const std::string q = shellQuote(dir);
    const auto untouched = snapshot(dir);
    auto expectBad = [&](const std::string& args, const std::string& named, int code) {
        const auto r = runCli("alpha-sweep " + args);
        EXPECT_EQ(r.exitCode, code) << args << "\n" << r.err;
        EXPECT_TRUE(oneLine(r.err)) << args << ": not one line:\n" << r.err;
        EXPECT_NE(r.err.find(named), std::string::npos) << args << ": does not name " << named << ":\n" << r.err;
    };
    expectBad("--experiment " + q + " --alpha 101", "101", 1);
    expectBad("--experiment " + q + " --alpha 0.5,abc", "'abc' is not a number", 1);
    expectBad("--experiment " + q + " --alpha -1", "outside 0-100", 1);
    expectBad("--experiment " + q, "--alpha", 1);
    expectBad("--experiment " + q + " --alpha 1 --threads x", "--threads", 1);
    expectBad("--experiment " + q + " --alpha 1 --local-cca-fit windowed", "--local-cca-fit", 1);
    EXPECT_EQ(snapshot(dir), untouched);

    // A folder without models.
    const std::string bare = copyOfTiny(work, "bare");
    fs::remove_all(bare + "/models");
    const auto bareBefore = snapshot(bare);
    expectBad("--experiment " + shellQuote(bare) + " --alpha 0.5", bare + "/models", 2);
    EXPECT_EQ(snapshot(bare), bareBefore);

    // An alpha folder that cannot be read, or one that is not an alpha: named, nothing trained.
    fs::create_directories(dir + "/alpha/0.25/models");
    writeFile(dir + "/alpha/0.25/alpha.json", "{\"alpha\": 0.25, ");
    const auto withBroken = snapshot(dir);
    expectBad("--experiment " + q + " --alpha 0.5", dir + "/alpha/0.25/alpha.json", 2);
    EXPECT_EQ(snapshot(dir), withBroken);
    fs::remove_all(dir + "/alpha/0.25");
    fs::create_directories(dir + "/alpha/notes");
    const auto withOther = snapshot(dir);
    expectBad("--experiment " + q + " --alpha 0.5", dir + "/alpha/notes", 2);
    EXPECT_EQ(snapshot(dir), withOther);
    EXPECT_FALSE(fs::exists(dir + "/alpha/0.5"));
    EXPECT_FALSE(fs::exists(dir + "/alpha_sweep.csv"));

    // A config.json asking for a local-CCA fit there is not: the file, named.
    fs::remove_all(dir + "/alpha/notes");
    std::string config = readFile(dir + "/config.json");
    const std::size_t at = config.find("\"fit\": \"sequence\"");
    ASSERT_NE(at, std::string::npos) << config;
    config.replace(at, std::string("\"fit\": \"sequence\"").size(), "\"fit\": \"windowed\"");
    writeFile(dir + "/config.json", config);
    const auto withBadFit = snapshot(dir);
    expectBad("--experiment " + q + " --alpha 0.5", dir + "/config.json", 2);
    EXPECT_EQ(snapshot(dir), withBadFit);
}

// The same config and seed give the same bytes at any thread count: every CSV and model file of
// `experiment --quick` and of `alpha-sweep --alpha 0.5` at --threads 1 and --threads 2.
TEST(AlphaSweepCli, Slow_ExperimentAndSweepAreByteIdenticalAtOneAndTwoThreads) {
    TempDir work;
    const ExperimentOptions o = tinyOptions();
    writeFile(work.file("tiny.json"), configJson(o.config));
    std::string takes;
    for (const auto& t : o.takes) takes += " --take " + shellQuote(t.audio + ":" + t.motion + ":" + t.segments);
    std::map<int, std::string> dirs;
    for (int threads : {1, 2}) {
        const std::string dir = work.file("t" + std::to_string(threads)), n = " --threads " + std::to_string(threads);
        auto r = runCli("experiment" + takes + " --split time:0.6,0.2,0.2 --config " + work.file("tiny.json") + " --quick" + n +
                        " --out " + dir);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        r = runCli("alpha-sweep --experiment " + shellQuote(dir) + " --alpha 0.5" + n);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        dirs[threads] = dir;
    }
    auto outputs = [](const std::string& dir) {
        std::map<std::string, std::string> files;
        for (const auto& e : fs::recursive_directory_iterator(dir)) {
            const std::string ext = e.path().extension().string();
            if (e.is_regular_file() && (ext == ".csv" || ext == ".hmm" || ext == ".npz"))
                files[fs::relative(e.path(), dir).string()] = readFile(e.path().string());
        }
        return files;
    };
    const auto one = outputs(dirs[1]), two = outputs(dirs[2]);
    std::vector<std::string> names;
    for (const auto& [name, bytes] : one) names.push_back(name);
    for (const std::string f : {"table1.csv", "table2.csv", "models/cccae.hmm", "models/regression_cccae.hmm", "predictions/cccae_pf_test.csv",
                                "alpha/0.5/models/cccae.hmm", "alpha/0.5/table2.csv", "alpha/0.5/predictions/cccae_test.csv", "alpha_sweep.csv"})
        EXPECT_TRUE(one.count(f)) << f << " missing";
    ASSERT_EQ(one.size(), two.size());
    for (const auto& [name, bytes] : one) {
        ASSERT_TRUE(two.count(name)) << name << " only at 1 thread";
        EXPECT_TRUE(two.at(name) == bytes) << name << " differs between 1 and 2 threads";
    }
}
