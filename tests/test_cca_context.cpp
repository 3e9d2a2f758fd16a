// The CCCAE's CCA context (cca_context.h): the filter's values, its analytic gradient through the
// deep-CCA objective against finite differences, the "auto" choice from lag curves, and the
// filter in the model file.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "headmotion/cca.h"
#include "headmotion/cca_context.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/experiment.h"
#include "headmotion/synth.h"
#include "headmotion/table.h"
#include "headmotion/model_file.h"
#include "headmotion/models.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::gaussian;

namespace {

nn::DenseLayer<double> randomTaps(int units, int k, std::uint64_t seed) {
    nn::DenseLayer<double> l;
    l.weight = gaussian(units, 2 * k + 1, seed);
    l.bias = gaussian(units, 1, seed + 1);
    return l;
}

// deepCca(filter(code)[first, first + count), motion): the objective the CCCAE's batch sees.
double objective(const nn::DenseLayer<double>& taps, const Eigen::MatrixXd& code, Eigen::Index first, Eigen::Index count,
                 const Eigen::MatrixXd& motion, const DeepCcaOptions& o) {
    return deepCca(applyContextFilter(taps, code, first, count), motion, o);
}

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return (a - b).norm() / std::max({a.norm(), b.norm(), 1e-300});
}

LagCurve curve(const std::string& feature, int peakFrames, double r, double chancePeak) {
    LagCurve c;
    c.feature = feature;
    c.axis = "rx";
    for (int lag = -100; lag <= 100; ++lag) {
        c.lagFrames.push_back(lag);
        c.r.push_back(lag == peakFrames ? r : 0.01);
    }
    c.peak = peakFrames + 100;
    c.chancePeak = chancePeak;
    return c;
}

}  // namespace

TEST(CcaContext, IdentityAtStartAndOneTapIsADelayWithEdgesRepeated) {
    const Eigen::MatrixXf code = gaussian(4, 20, 3).cast<float>();
    const nn::Mlp identity = makeContextFilter(4, 6);
    ASSERT_EQ(identity.layers.size(), 1u);
    EXPECT_EQ(contextOf(identity.layers[0]), 6);
    EXPECT_EQ(applyContextFilter(identity.layers[0], code, 0, 20), code);

    // Only tap j = K − 5: h(t) = code(t − 5), the first frame repeated before the start.
    nn::DenseLayer<float> delay = identity.layers[0];
    delay.weight.setZero();
    delay.weight.col(1).setOnes();
    const Eigen::MatrixXf h = applyContextFilter(delay, code, 0, 20);
    for (Eigen::Index t = 0; t < 20; ++t) EXPECT_EQ(h.col(t), code.col(std::max<Eigen::Index>(0, t - 5))) << t;
    // A window of frames gives the same columns as the whole sequence.
    EXPECT_EQ(applyContextFilter(delay, code, 7, 9), h.middleCols(7, 9));
}

TEST(CcaContext, GradientThroughTheFilterAndDeepCcaMatchesFiniteDifferences) {
    // 5 units, ±3 frames, 60 frames of which 40 (from frame 10) are paired with a motion that
    // follows unit 0 by two frames, so the objective is far from both 0 and its maximum.
    const int units = 5, k = 3;
    const Eigen::Index n = 60, first = 10, count = 40;
    const Eigen::MatrixXd code = gaussian(units, n, 11);
    Eigen::MatrixXd motion = gaussian(3, count, 12) * 0.5;
    for (Eigen::Index i = 0; i < count; ++i) motion(0, i) += code(0, first + i - 2);
    const nn::DenseLayer<double> taps = randomTaps(units, k, 13);
    DeepCcaOptions o;
    o.components = 2;

    Eigen::MatrixXd dH;
    const double value = deepCca(applyContextFilter(taps, code, first, count), motion, o, &dH);
    ASSERT_GT(value, 0.1);
    Eigen::MatrixXd dCode = Eigen::MatrixXd::Zero(units, n);
    nn::MlpGradients<double> g;
    g.weight.push_back(Eigen::MatrixXd::Zero(units, 2 * k + 1));
    g.bias.push_back(Eigen::VectorXd::Zero(units));
    contextFilterBackward(taps, code, first, count, dH, dCode, g);

    const double step = 1e-6;
    Eigen::MatrixXd numCode(units, n), numTaps(units, 2 * k + 1);
    Eigen::MatrixXd c = code;
    for (Eigen::Index i = 0; i < c.size(); ++i) {
        const double keep = c.data()[i];
        c.data()[i] = keep + step;
        const double up = objective(taps, c, first, count, motion, o);
        c.data()[i] = keep - step;
        const double down = objective(taps, c, first, count, motion, o);
        c.data()[i] = keep;
        numCode.data()[i] = (up - down) / (2 * step);
    }
    nn::DenseLayer<double> t = taps;
    for (Eigen::Index i = 0; i < t.weight.size(); ++i) {
        const double keep = t.weight.data()[i];
        t.weight.data()[i] = keep + step;
        const double up = objective(t, code, first, count, motion, o);
        t.weight.data()[i] = keep - step;
        const double down = objective(t, code, first, count, motion, o);
        t.weight.data()[i] = keep;
        numTaps.data()[i] = (up - down) / (2 * step);
    }
    EXPECT_LT(relativeError(dCode, numCode), 1e-6);
    EXPECT_LT(relativeError(g.weight[0], numTaps), 1e-6);
    // Frames that no tap reaches get no gradient; the edge-repeated ones do.
    EXPECT_EQ(dCode.col(first - k - 1).norm(), 0.0);
    EXPECT_GT(dCode.col(first - k).norm(), 0.0);
    EXPECT_LT(g.bias[0].norm(), 1e-9);  // the CCA centres h: a bias changes nothing
}

TEST(CcaContext, AutoTakesTheLargestClearedLagAwayFromZero) {
    std::string why;
    // A cleared peak at +200 ms: K = 20 + 10 frames of slack.
    EXPECT_EQ(chooseCcaContext({curve("energy", 20, 0.5, 0.1), curve("mfcc", 3, 0.9, 0.1)}, &why), 30);
    EXPECT_NE(why.find("K = 30 frames (energy rx peaks at +200 ms"), std::string::npos) << why;
    // A motion that leads the speech counts by its size.
    EXPECT_EQ(chooseCcaContext({curve("energy", -12, -0.4, 0.1)}), 22);
    // Peaks within 30 ms of 0, or less than 1.5 times the chance peak, leave the paper's term.
    EXPECT_EQ(chooseCcaContext({curve("energy", 3, 0.9, 0.1), curve("f0", 40, 0.08, 0.1), curve("mfcc", 33, 0.14, 0.1)}, &why), 0);
    EXPECT_NE(why.find("K = 0"), std::string::npos) << why;
    EXPECT_EQ(chooseCcaContext({}), 0);
    // Never beyond ±500 ms.
    EXPECT_EQ(chooseCcaContext({curve("energy", 90, 0.5, 0.1)}), kMaxCcaContext);
}

TEST(CcaContext, TheFilterIsSavedWithTheEmbedderAndABadOneIsAnError) {
    CccaeConfig config;
    config.encoderHidden = {8};
    config.bottleneck = 4;
    WaveformEmbedder m = makeEmbedder(config, "cccae", 1.0, 5);
    m.input.mean = Eigen::VectorXf::Zero(kFrameLength);
    m.input.scale = Eigen::VectorXf::Ones(kFrameLength);
    m.motion.mean = Eigen::VectorXf::Zero(3);
    m.motion.scale = Eigen::VectorXf::Ones(3);
    m.ccaFilter = makeContextFilter(4, 2);
    m.ccaFilter.layers[0].weight(1, 0) = 0.25f;
    const Eigen::MatrixXf wave = gaussian(kFrameLength, 30, 9).cast<float>();
    EXPECT_EQ(m.embed(wave), m.net.encode(m.normalise(wave)));  // W is the frame's own code

    test::TempDir dir;
    saveModelFile(dir.file("m.hmm"), toModelFile(m));
    const WaveformEmbedder back = embedderFromFile(loadModelFile(dir.file("m.hmm")), dir.file("m.hmm"));
    ASSERT_EQ(back.ccaFilter.layers.size(), 1u);
    EXPECT_EQ(back.ccaFilter.layers[0].weight, m.ccaFilter.layers[0].weight);
    EXPECT_EQ(back.embed(wave), m.embed(wave));

    ModelFile f = toModelFile(m);
    f.nets["cca_filter"] = makeContextFilter(3, 2);  // 3 units for a 4-unit bottleneck
    try {
        embedderFromFile(f, "x.hmm");
        FAIL() << "a filter of the wrong width was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("x.hmm:entry cca_filter: is not a linear filter of the 4 bottleneck units"), std::string::npos)
            << e.what();
    }
}

TEST(CcaContext, ANegativeOrHugeContextIsAOneLineErrorWithNothingWritten) {
    test::TempDir dir;
    for (const std::string k : {"-1", "101"}) {
        const test::CommandResult r = test::runCli("experiment --take a.wav:a.bvh --cca-context " + k + " --out " + test::shellQuote(dir.file("out")));
        EXPECT_EQ(r.exitCode, 1) << "outside the option's range: a usage error\n" << r.err;
        EXPECT_NE(r.err.find("headmotion experiment: --cca-context must be auto or frames in [0, 100], got " + k), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(test::fileExists(dir.file("out")));
    }
    // In a config file too, where "auto" is the other value.
    test::writeFile(dir.file("c.json"), "{\"cccae\": {\"cca_context\": \"often\"}}");
    try {
        loadConfig(dir.file("c.json"));
        FAIL() << "accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("c.json:key cccae.cca_context: expected \"auto\" or an integer in [0, 100] (frames)"), std::string::npos)
            << e.what();
    }
    test::writeFile(dir.file("a.json"), "{\"cccae\": {\"cca_context\": \"auto\"}}");
    EXPECT_EQ(loadConfig(dir.file("a.json")).cccae.ccaContext, kCcaContextAuto);
    EXPECT_NE(configJson(loadConfig(dir.file("a.json"))).find("\"cca_context\": \"auto\""), std::string::npos);
}

// A small lagged corpus end to end: "auto" reads the planted 200 ms from the training split's
// lag analysis (K = 20 + 10), config.json records the number, the CCCAE keeps its filter, and
// Table 1 gets every feature again at the coupling lag.
TEST(CcaContext, Slow_AutoOnALaggedCorpusChoosesKAndTable1AddsTheLaggedRows) {
    test::TempDir dir;
    SynthOptions so;
    so.voice = "builtin";
    so.minTakeSeconds = so.maxTakeSeconds = 60;
    so.lagMs = 200;
    const SynthReport corpus = synthCorpus(3, 8, dir.file("corpus"), so);
    ExperimentOptions o;
    for (const auto& t : corpus.takes) o.takes.push_back({t.wav, t.bvh, t.segments});
    o.split = parseSplit("takes:0/1/2");
    o.config = test::tinyConfig();
    o.config.cccae.ccaContext = kCcaContextAuto;
    o.outDir = dir.file("exp");
    const ExperimentResults r = runExperiment(o);
    EXPECT_EQ(r.config.cccae.ccaContext, 30) << r.ccaContext;
    EXPECT_NE(r.ccaContext.find("cca_context auto: K = 30 frames"), std::string::npos) << r.ccaContext;
    EXPECT_NE(test::readFile(o.outDir + "/config.json").find("\"cca_context\": 30"), std::string::npos);
    EXPECT_NE(test::readFile(o.outDir + "/report.md").find("cca_context auto: K = 30 frames"), std::string::npos);
    const ModelSet models = loadModels(o.outDir + "/models");
    ASSERT_EQ(models.embedders.at("cccae").ccaFilter.layers.size(), 1u);
    EXPECT_EQ(models.embedders.at("cccae").ccaFilter.layers[0].weight.cols(), 61);
    int lagged = 0, same = 0;
    for (const Table1Row& row : r.table1) (row.lagMs == 200 ? lagged : same) += row.lagMs == 200 || row.lagMs == 0 ? 1 : 0;
    EXPECT_EQ(lagged, 6 * 3) << "six features, three splits";
    EXPECT_EQ(same, 6 * 3);
    const TextTable t1 = readTextCsv(o.outDir + "/table1.csv");
    EXPECT_EQ(t1.columns.back(), "lag_ms");
}
