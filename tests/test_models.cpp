// Config, the three models, their files.
#include <gtest/gtest.h>
#include "build_paths.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <random>

#include "headmotion/cca.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/models.h"
#include "headmotion/systems.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::TempDir;

using headmotion::test::inputErrorOf;

TEST(Config, DefaultsRoundTripThroughJson) {
    ExperimentConfig c;
    c.cccae.alpha = 0.5;
    c.regression.hidden = {64, 32};
    c.postfilter.corruption = "none";
    c.seed = 42;
    const std::string text = configJson(c);
    const ExperimentConfig back = parseConfig(text, "c.json");
    EXPECT_EQ(configJson(back), text);
    EXPECT_DOUBLE_EQ(back.cccae.alpha, 0.5);
    EXPECT_EQ(back.regression.hidden, (std::vector<int>{64, 32}));
    EXPECT_EQ(back.seed, 42u);
}

TEST(Config, PaperDefaults) {
    const ExperimentConfig c;
    EXPECT_EQ(c.cccae.bottleneck, 30);
    EXPECT_DOUBLE_EQ(c.cccae.alpha, 1.0);
    EXPECT_EQ(c.cccae.ccaComponents, 3);
    EXPECT_GE(c.cccae.train.batch, 500);
    EXPECT_EQ(c.regression.context, 25);
    EXPECT_EQ(c.postfilter.window, 50);
    EXPECT_DOUBLE_EQ(c.regression.train.learningRate, 2e-4);  // the paper's Adam rate
    EXPECT_DOUBLE_EQ(c.postfilter.train.learningRate, 2e-4);
    EXPECT_DOUBLE_EQ(c.cccae.train.learningRate, 1e-3);       // ours: the README says why
    EXPECT_EQ(c.metrics.window, 300);
    EXPECT_GE(c.metrics.shifts, 20);
}

TEST(Config, AssetIsTheDefaults) {
    const std::string asset = test::readFile(std::string(HEADMOTION_SOURCE_DIR) + "/assets/default-config.json");
    EXPECT_EQ(asset, configJson(ExperimentConfig{})) << "assets/default-config.json is out of date";
}

TEST(Config, UnknownKeyNamesKeyAndFile) {
    const std::string e = inputErrorOf([] { parseConfig(R"({"cccae": {"bottlenek": 30}})", "my.json"); });
    EXPECT_NE(e.find("my.json"), std::string::npos) << e;
    EXPECT_NE(e.find("cccae.bottlenek"), std::string::npos) << e;
    EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, WrongTypeNamesKey) {
    const std::string e = inputErrorOf([] { parseConfig(R"({"cccae": {"alpha": "one"}})", "my.json"); });
    EXPECT_NE(e.find("cccae.alpha"), std::string::npos) << e;
    EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
    const std::string e2 = inputErrorOf([] { parseConfig(R"({"regression": {"hidden": [512, "x"]}})", "my.json"); });
    EXPECT_NE(e2.find("regression.hidden"), std::string::npos) << e2;
    const std::string e3 = inputErrorOf([] { parseConfig(R"({"metrics": {"shifts": 5}})", "my.json"); });
    EXPECT_NE(e3.find("metrics.shifts"), std::string::npos) << e3;
    const std::string e4 = inputErrorOf([] { parseConfig("{\"seed\": 1,", "my.json"); });
    EXPECT_NE(e4.find("my.json"), std::string::npos) << e4;
}

TEST(Config, FormatVersionIsWrittenAndANewerOneIsRefused) {
    const std::string text = configJson(ExperimentConfig{});
    EXPECT_EQ(text.substr(0, text.find(',')), "{\n  \"format_version\": " + std::to_string(kConfigFormatVersion));
    // A file without one takes the defaults for what it leaves out.
    EXPECT_EQ(parseConfig(R"({"seed": 7})", "partial.json").seed, 7u);
    EXPECT_EQ(parseConfig(R"({"seed": 7})", "partial.json").metrics.fit, ExperimentConfig{}.metrics.fit);
    // Version 1 had no local-CCA fit: its experiments were scored per window, and read so.
    const ExperimentConfig v1 = parseConfig(R"({"format_version": 1, "seed": 7})", "v1.json");
    EXPECT_EQ(v1.seed, 7u);
    EXPECT_EQ(v1.metrics.fit, LocalCcaFit::kWindow);
    EXPECT_EQ(parseConfig(R"({"format_version": 1, "metrics": {"local_cca": {"fit": "train"}}})", "v1.json").metrics.fit,
              LocalCcaFit::kTrain);
    EXPECT_EQ(parseConfig(configJson(ExperimentConfig{}), "v2.json").metrics.fit, ExperimentConfig{}.metrics.fit);
    EXPECT_EQ(inputErrorOf([] { parseConfig(R"({"format_version": 3, "seed": 7})", "new.json"); }),
              "new.json:key format_version: version 3 is newer than this build reads (2): use a newer headmotion");
    EXPECT_EQ(inputErrorOf([] { parseConfig(R"({"metrics": {"local_cca": {"fit": "windowed"}}})", "fit.json"); }),
              "fit.json:key metrics.local_cca.fit: unknown local CCA fit \"windowed\" (window, sequence or train)");
    EXPECT_NE(inputErrorOf([] { parseConfig(R"({"format_version": "x"})", "bad.json"); }).find("bad.json:key format_version"),
              std::string::npos);
}

TEST(Config, QuickShrinksEpochs) {
    const ExperimentConfig q = quickConfig(ExperimentConfig{});
    EXPECT_TRUE(q.quick);
    EXPECT_LE(q.cccae.train.epochs, q.quickEpochs);
    EXPECT_LE(q.regression.train.epochs, q.quickEpochs);
    EXPECT_LE(q.postfilter.train.epochs, q.quickEpochs);
}

TEST(Models, ContextWindowsRepeatEdgeFrames) {
    Eigen::MatrixXf x(2, 4);
    x << 0, 1, 2, 3, 10, 11, 12, 13;
    const Eigen::MatrixXf w = contextWindows(x, {0, 3}, 1);
    ASSERT_EQ(w.rows(), 6);
    // frame 0: columns -1 (clamped to 0), 0, 1
    EXPECT_EQ(w(0, 0), 0);
    EXPECT_EQ(w(2, 0), 0);
    EXPECT_EQ(w(4, 0), 1);
    EXPECT_EQ(w(5, 0), 11);
    // frame 3: columns 2, 3, 4 (clamped to 3)
    EXPECT_EQ(w(0, 1), 2);
    EXPECT_EQ(w(4, 1), 3);
}

TEST(Models, ConstantBottleneckGivesFiniteCcaTraining) {
    // A waveform of all zeros makes every bottleneck constant: the CCA term must stay finite.
    CccaeConfig c;
    c.encoderHidden = {16};
    c.bottleneck = 4;
    c.ccaComponents = 3;
    c.train = {2, 128, 0, 1, 1e-3};
    Eigen::MatrixXf wave = Eigen::MatrixXf::Zero(100, 600), motion = Eigen::MatrixXf::Random(3, 600);
    FrameMask mask(600, 1);
    std::vector<SequenceView> seq{{&wave, &motion, &mask}};
    WaveformEmbedder m = makeEmbedder(c, "cccae", 1.0, 3);
    const EmbedderTraining t = trainEmbedder(m, seq, seq, c, 5, {});
    ASSERT_FALSE(t.fineTuning.history.empty());
    for (const auto& r : t.fineTuning.history) EXPECT_TRUE(std::isfinite(r.trainLoss));
    EXPECT_TRUE(std::isfinite(t.validCca));
    EXPECT_TRUE(m.embed(wave).allFinite());
}

TEST(Models, NanInputStopsWithModelEpochBatch) {
    CccaeConfig c;
    c.encoderHidden = {8};
    c.bottleneck = 4;
    c.train = {2, 100, 0, 0, 1e-3};
    Eigen::MatrixXf wave = Eigen::MatrixXf::Random(100, 400), motion = Eigen::MatrixXf::Random(3, 400);
    FrameMask mask(400, 1);
    std::vector<SequenceView> train{{&wave, &motion, &mask}};
    WaveformEmbedder m = makeEmbedder(c, "cccae", 1.0, 3);
    pretrainEmbedder(m, train, {}, c, 1, {});  // normalisers from clean data
    wave(5, 7) = std::nanf("");
    try {
        trainEmbedder(m, train, {}, c, 1, {}, &m);
        FAIL() << "no error";
    } catch (const nn::TrainingError& e) {
        const std::string s = e.what();
        EXPECT_NE(s.find("cccae"), std::string::npos) << s;
        EXPECT_NE(s.find("epoch 1"), std::string::npos) << s;
        EXPECT_NE(s.find("batch"), std::string::npos) << s;
    }
}

TEST(Models, CccaeRaisesValidationCcaOverAe) {
    // Three strong latent factors spread over the waveform dimensions (what a 3-unit
    // reconstruction bottleneck keeps) and one weak factor that drives the motion: the CCA term
    // must pull the weak factor into the bottleneck, reconstruction alone does not.
    const int n = 6000;
    std::mt19937_64 rng(1);
    std::normal_distribution<float> g(0, 1);
    Eigen::MatrixXf mix = Eigen::MatrixXf::Zero(100, 4);
    for (int i = 0; i < 100; ++i) {
        for (int k = 0; k < 3; ++k) mix(i, k) = 2.0f * g(rng);
        mix(i, 3) = 0.4f * g(rng);
    }
    Eigen::MatrixXf wave(100, n), motion(3, n);
    for (int t = 0; t < n; ++t) {
        Eigen::Vector4f z(g(rng), g(rng), g(rng), g(rng));
        for (int i = 0; i < 100; ++i) wave(i, t) = mix.row(i).dot(z) + 0.3f * g(rng);
        motion(0, t) = z(3) + 0.3f * g(rng);
        motion(1, t) = g(rng);
        motion(2, t) = g(rng);
    }
    Eigen::MatrixXf wv = wave.rightCols(1500), mv = motion.rightCols(1500);
    Eigen::MatrixXf wt = wave.leftCols(4500), mt = motion.leftCols(4500);
    FrameMask mtMask(4500, 1), mvMask(1500, 1);
    std::vector<SequenceView> train{{&wt, &mt, &mtMask}}, valid{{&wv, &mv, &mvMask}};
    CccaeConfig c;
    c.encoderHidden = {32};
    c.bottleneck = 3;
    c.ccaComponents = 1;
    c.train = {15, 512, 0, 1, 2e-3};
    WaveformEmbedder pre = makeEmbedder(c, "pre", 0, 1);
    pretrainEmbedder(pre, train, valid, c, 2, {});
    WaveformEmbedder ae = makeEmbedder(c, "ae", 0.0, 1), cccae = makeEmbedder(c, "cccae", 1.0, 1);
    const EmbedderTraining a = trainEmbedder(ae, train, valid, c, 3, {}, &pre);
    const EmbedderTraining b = trainEmbedder(cccae, train, valid, c, 3, {}, &pre);
    EXPECT_GT(b.validCca, a.validCca + 0.1) << "AE " << a.validCca << ", CCCAE " << b.validCca;
}

TEST(Models, RegressorLearnsALaggedRelation) {
    const int n = 4000, d = 2;
    Eigen::MatrixXf f(d, n), m(3, n);
    std::mt19937_64 rng(2);
    std::normal_distribution<float> g(0, 1);
    for (int t = 0; t < n; ++t) f.col(t) << g(rng), g(rng);
    for (int t = 0; t < n; ++t) {
        m(0, t) = t >= 3 ? f(0, t - 3) : 0;  // 3 frames later
        m(1, t) = 0.5f * (t + 2 < n ? f(1, t + 2) : 0);
        m(2, t) = g(rng);
    }
    Eigen::MatrixXf ft = f.leftCols(3000), mt = m.leftCols(3000), fv = f.rightCols(1000), mv = m.rightCols(1000);
    FrameMask a(3000, 1), b(1000, 1);
    RegressionConfig c;
    c.context = 4;
    c.hidden = {32};
    c.train = {40, 128, 5, 0, 3e-3};
    ContextRegressor r = makeRegressor(c, "x", d, 1);
    trainRegressor(r, {{&ft, &mt, &a}}, {{&fv, &mv, &b}}, c, 1, {}, "M_x");
    const Eigen::MatrixXf p = r.predict(fv);
    const double err0 = (p.row(0) - mv.row(0)).squaredNorm() / mv.row(0).squaredNorm();
    EXPECT_LT(err0, 0.2);

    // Early stopping on local CCA: the kept net is the best epoch's, and the loss it reports is
    // 1 - the validation local CCA of that net, with the metric options given.
    MetricOptions metric;
    metric.window = 200;
    metric.hop = 100;
    for (const char* stop : {"local_cca", "mse"}) {
        c.stopOn = stop;
        ContextRegressor q = makeRegressor(c, "x", d, 1);
        const RegressorTraining t = trainRegressor(q, {{&ft, &mt, &a}}, {{&fv, &mv, &b}}, c, 1, {}, "M_x", metric);
        const Eigen::MatrixXf pv = q.predict(fv);
        // Early stopping always uses the per-window fit, whatever the scoring definition.
        MetricOptions perWindow = metric;
        perWindow.fit = LocalCcaFit::kWindow;
        const double lcca = localCcaSummary(pv.cast<double>(), mv.cast<double>(), b, perWindow).mean;
        const double mse = (q.target.apply(pv) - q.target.apply(mv)).squaredNorm() / double(3 * pv.cols());
        EXPECT_NEAR(t.fineTuning.bestValidLoss, std::string(stop) == "mse" ? mse : 1.0 - lcca, 1e-5) << stop;
        EXPECT_GT(lcca, 0.8) << stop;
    }
}

TEST(Models, PostFilterKeepsLengthAndSmooths) {
    const int n = 1500;
    Eigen::MatrixXf clean(3, n);
    for (int t = 0; t < n; ++t)
        for (int a = 0; a < 3; ++a) clean(a, t) = 0.1f * std::sin(0.02f * float(t) * float(a + 1) + float(a));
    FrameMask mask(n, 1);
    PostFilterConfig c;
    c.window = 20;
    c.hidden = {64, 16};
    c.train = {12, 128, 0, 1, 3e-3};
    c.trainHop = 2;
    c.jitter = 0.5;
    PostFilter pf = makePostFilter(c, 4);
    trainPostFilter(pf, {{&clean, &clean, &mask}}, {}, c, 4, {});
    Eigen::MatrixXf noisy = clean;
    std::mt19937_64 rng(5);
    std::normal_distribution<float> g(0, 0.03f);
    for (int t = 0; t < n; ++t)
        for (int a = 0; a < 3; ++a) noisy(a, t) += g(rng);
    const Eigen::MatrixXf out = pf.apply(noisy);
    ASSERT_EQ(out.cols(), n);
    EXPECT_LT((out - clean).squaredNorm(), (noisy - clean).squaredNorm());
    EXPECT_EQ(pf.apply(noisy.leftCols(7)).cols(), 7);  // shorter than the window
}

TEST(Models, SaveLoadRoundTripAndCorruptFile) {
    TempDir dir;
    ModelSet set;
    CccaeConfig cc;
    cc.encoderHidden = {8};
    cc.bottleneck = 4;
    cc.muLaw = 255;
    WaveformEmbedder e = makeEmbedder(cc, "cccae", 1.0, 1);
    e.input.mean = Eigen::VectorXf::Zero(100);
    e.input.scale = Eigen::VectorXf::Ones(100);
    e.motion.mean = Eigen::VectorXf::Zero(3);
    e.motion.scale = Eigen::VectorXf::Ones(3);
    set.embedders["cccae"] = e;
    RegressionConfig rc;
    rc.context = 2;
    rc.hidden = {5};
    ContextRegressor r = makeRegressor(rc, "cccae", 4, 2);
    r.input.mean = Eigen::VectorXf::Constant(4, 0.5f);
    r.input.scale = Eigen::VectorXf::Constant(4, 2.0f);
    r.target.mean = Eigen::VectorXf::Zero(3);
    r.target.scale = Eigen::VectorXf::Ones(3);
    set.regressors["cccae"] = r;
    set.configJson = configJson(ExperimentConfig{});
    saveModels(dir.path(), set);
    const ModelSet back = loadModels(dir.path());
    ASSERT_EQ(back.regressors.count("cccae"), 1u);
    Eigen::MatrixXf w = Eigen::MatrixXf::Random(100, 30);
    EXPECT_EQ(back.embedders.at("cccae").embed(w), e.embed(w));
    const Eigen::MatrixXf feats = e.embed(w);
    EXPECT_EQ(back.regressors.at("cccae").predict(feats), r.predict(feats));
    EXPECT_TRUE(test::fileExists(dir.file("cccae.npz")));
    EXPECT_EQ(back.embedders.at("cccae").muLaw, 255.0);
    // The input is companded: the same net on linear samples gives other features.
    WaveformEmbedder linear = e;
    linear.muLaw = 0;
    EXPECT_GT((linear.embed(w) - e.embed(w)).cwiseAbs().maxCoeff(), 1e-3f);
    // A file from before companding existed (no mu_law entry) reads as linear samples.
    ModelFile old = toModelFile(e);
    old.texts.erase("mu_law");
    saveModelFile(dir.file("old.hmm"), old);
    EXPECT_EQ(embedderFromFile(loadModelFile(dir.file("old.hmm")), dir.file("old.hmm")).muLaw, 0.0);

    // Truncate one file: a one-line error naming it.
    std::string bytes = test::readFile(dir.file("regression_cccae.hmm"));
    test::writeFile(dir.file("regression_cccae.hmm"), bytes.substr(0, bytes.size() / 2));
    const std::string err = inputErrorOf([&] { loadModels(dir.path()); });
    EXPECT_NE(err.find("regression_cccae.hmm"), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos);
    // A model of another kind under the name.
    test::writeFile(dir.file("regression_cccae.hmm"), test::readFile(dir.file("cccae.hmm")));
    const std::string err2 = inputErrorOf([&] { loadModels(dir.path()); });
    EXPECT_NE(err2.find("expected a regressor model"), std::string::npos) << err2;
}

TEST(Models, FileNamesOfEachSystem) {
    using Files = std::vector<std::string>;
    EXPECT_EQ(modelFileNames("mfcc"), (Files{"regression_mfcc.hmm"}));
    EXPECT_EQ(modelFileNames("ae"), (Files{"ae.hmm", "regression_ae.hmm"}));
    EXPECT_EQ(modelFileNames("cccae_pf"), (Files{"cccae.hmm", "regression_cccae.hmm", "postfilter.hmm"}));
    EXPECT_TRUE(modelFileNames("nope").empty());
    EXPECT_EQ(embedderIds(), (Files{"ae", "cccae"}));
    EXPECT_EQ(pretrainedFileName(), "pretrained.hmm");
}
