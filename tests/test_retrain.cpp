// Retrainer (retrain.h): the alpha slider's engine. Small synthetic models and data: a cache hit
// gives the identical predictions, a retrain starts from the last weights (not a fresh net),
// cancel stops it without touching the cache, snapshots follow the epochs, and the data are
// cut from an experiment folder the way the experiment cut them.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/retrain.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;

namespace {

ExperimentConfig smallConfig() {
    ExperimentConfig c;
    c.threads = 1;
    c.cccae.encoderHidden = {24, 12};
    c.cccae.bottleneck = 6;
    c.cccae.train = {3, 256, 0, 0, 1e-3};
    c.regression.context = 3;
    c.regression.hidden = {16};
    c.regression.train = {3, 256, 0, 0, 1e-3};
    c.postfilter.window = 10;
    c.postfilter.hidden = {16, 8};
    return c;
}

// Waveform frames whose energy drives the motion, so the CCA term has something to find.
RetrainData syntheticData() {
    RetrainData d;
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    const Eigen::Index lengths[3] = {1500, 400, 400};
    Eigen::Index start = 0;
    for (int s = 0; s < 3; ++s) {
        RetrainPiece p;
        p.split = s;
        p.start = start;
        const Eigen::Index n = lengths[s];
        p.waveform.resize(kFrameLength, n);
        p.motion.resize(3, n);
        for (Eigen::Index t = 0; t < n; ++t) {
            const double time = double(start + t) / 100.0;
            const float energy = float(0.2 + 0.15 * std::sin(1.7 * time) + 0.1 * std::sin(0.6 * time));
            for (int i = 0; i < kFrameLength; ++i) p.waveform(i, t) = energy * noise(rng);
            p.motion.col(t) << energy * 0.5f, float(0.1 * std::sin(0.9 * time)), float(0.05 * std::cos(1.3 * time));
        }
        p.speaking.assign(std::size_t(n), 1);
        start += n;
        d.pieces.push_back(std::move(p));
    }
    return d;
}

ModelSet syntheticModels(const ExperimentConfig& c) {
    ModelSet m;
    WaveformEmbedder e = makeEmbedder(c.cccae, "cccae", 1.0, 11);
    RetrainData data = syntheticData();
    std::vector<SequenceView> tr{{&data.pieces[0].waveform, &data.pieces[0].motion, &data.pieces[0].speaking}};
    pretrainEmbedder(e, tr, {}, c.cccae, 3, {});  // fits the normalisers
    ContextRegressor r = makeRegressor(c.regression, "cccae", c.cccae.bottleneck, 12);
    const Eigen::MatrixXf w = e.embed(data.pieces[0].waveform);
    std::vector<SequenceView> trw{{&w, &data.pieces[0].motion, &data.pieces[0].speaking}};
    RegressionConfig rc = c.regression;
    rc.train.epochs = 1;
    trainRegressor(r, trw, {}, rc, 4, {}, "M_cccae");
    m.embedders["cccae"] = e;
    m.regressors["cccae"] = r;
    m.postfilter = makePostFilter(c.postfilter, 13);
    m.postfilter.motion = Normaliser::fit(data.pieces[0].motion, {});
    m.hasPostfilter = true;
    return m;
}

double distance(const nn::Mlp& a, const nn::Mlp& b) {
    double d = 0;
    for (std::size_t i = 0; i < a.layers.size(); ++i) d += (a.layers[i].weight - b.layers[i].weight).squaredNorm();
    return std::sqrt(d);
}

}  // namespace

TEST(Retrain, LoadedModelsAreTheFirstCacheEntryAndPredictTheShownSplit) {
    const ExperimentConfig c = smallConfig();
    const ModelSet models = syntheticModels(c);
    Retrainer r(models, syntheticData(), c, "test");
    EXPECT_DOUBLE_EQ(r.loadedAlpha(), 1.0);
    const RetrainResult* loaded = r.cached(1.0, 17);  // the loaded alpha matches any epochs
    ASSERT_NE(loaded, nullptr);
    ASSERT_EQ(loaded->predictions.at("cccae").cols(), 400);
    ASSERT_EQ(loaded->predictions.at("cccae_pf").cols(), 400);
    // The same path as predictMotion per piece: regression on W_CCCAE of the test piece.
    const RetrainData data = syntheticData();
    const Eigen::MatrixXf expected = models.regressors.at("cccae").predict(models.embedders.at("cccae").embed(data.pieces[2].waveform));
    EXPECT_LT((loaded->predictions.at("cccae") - expected).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_EQ(r.cached(0.5, 3), nullptr);
}

TEST(Retrain, CacheHitReturnsIdenticalPredictionsAtOnce) {
    const ExperimentConfig c = smallConfig();
    Retrainer r(syntheticModels(c), syntheticData(), c);
    const RetrainResult first = r.retrain(0.25, 2);
    ASSERT_FALSE(first.cancelled);
    EXPECT_FALSE(first.fromCache);
    EXPECT_EQ(r.cacheSize(), 2u);
    r.retrain(2.0, 2);  // another alpha in between
    const auto t0 = std::chrono::steady_clock::now();
    const RetrainResult again = r.retrain(0.25, 2);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(again.fromCache);
    EXPECT_LT(seconds, 0.05);
    ASSERT_EQ(again.predictions.at("cccae").cols(), first.predictions.at("cccae").cols());
    EXPECT_TRUE(again.predictions.at("cccae") == first.predictions.at("cccae"));
    EXPECT_TRUE(again.predictions.at("cccae_pf") == first.predictions.at("cccae_pf"));
    // Moving back to the loaded alpha is a hit too, with the loaded predictions.
    const RetrainResult back = r.retrain(1.0, 2);
    EXPECT_TRUE(back.fromCache);
    EXPECT_TRUE(back.predictions.at("cccae") == r.cached(1.0, 0)->predictions.at("cccae"));
}

TEST(Retrain, WarmStartMovesTheLoadedWeightsNotAFreshNet) {
    const ExperimentConfig c = smallConfig();
    const ModelSet models = syntheticModels(c);
    Retrainer r(models, syntheticData(), c);
    const RetrainResult res = r.retrain(0.0, 1);
    ASSERT_FALSE(res.cancelled);
    EXPECT_DOUBLE_EQ(res.embedder.alpha, 0.0);
    const nn::Mlp& loaded = models.embedders.at("cccae").net.encoder;
    const nn::Mlp fresh = makeEmbedder(c.cccae, "cccae", 0.0, 99).net.encoder;
    const double moved = distance(res.embedder.net.encoder, loaded);
    EXPECT_GT(moved, 0.0) << "training did not change the weights";
    EXPECT_LT(moved, 0.5 * distance(res.embedder.net.encoder, fresh)) << "not warm-started from the loaded weights";
    EXPECT_GT(distance(res.regressor.net, models.regressors.at("cccae").net), 0.0);
    // The next retrain starts from this result.
    EXPECT_TRUE(r.warmStart().embedder.net.encoder.layers[0].weight == res.embedder.net.encoder.layers[0].weight);
    // And the predictions changed with the weights.
    EXPECT_FALSE(res.predictions.at("cccae") == r.cached(1.0, 0)->predictions.at("cccae"));
}

TEST(Retrain, CancelStopsBetweenBatchesAndLeavesCacheAndWarmStart) {
    ExperimentConfig c = smallConfig();
    c.cccae.train.epochs = 50;
    Retrainer r(syntheticModels(c), syntheticData(), c);
    std::atomic<bool> cancel{false};
    int snapshots = 0;
    RetrainHooks h;
    h.cancel = &cancel;
    h.onSnapshot = [&](const RetrainSnapshot& s) {
        ++snapshots;
        if (s.stage == "CCCAE" && s.epoch == 1) cancel = true;
    };
    const auto before = r.warmStart().embedder.net.encoder.layers[0].weight;
    const RetrainResult res = r.retrain(0.5, 50, h);
    EXPECT_TRUE(res.cancelled);
    EXPECT_EQ(snapshots, 1) << "training went on after the cancel flag";
    EXPECT_TRUE(res.predictions.empty());
    EXPECT_EQ(r.cached(0.5, 50), nullptr);
    EXPECT_EQ(r.cacheSize(), 1u);
    EXPECT_TRUE(r.warmStart().embedder.net.encoder.layers[0].weight == before);
}

TEST(Retrain, SnapshotsFollowEveryEpochWithPredictionsInTheRegressionStage) {
    const ExperimentConfig c = smallConfig();
    Retrainer r(syntheticModels(c), syntheticData(), c);
    std::vector<RetrainSnapshot> seen;
    RetrainHooks h;
    h.onSnapshot = [&](const RetrainSnapshot& s) { seen.push_back(s); };
    r.retrain(0.5, 2, h);
    int cccae = 0, regression = 0;
    for (const auto& s : seen) {
        EXPECT_DOUBLE_EQ(s.alpha, 0.5);
        if (s.stage == "CCCAE") {
            ++cccae;
            EXPECT_TRUE(s.predictions.empty());
            EXPECT_TRUE(std::isfinite(s.cca));
        } else {
            ++regression;
            ASSERT_EQ(s.predictions.at("cccae").cols(), 400);
            EXPECT_TRUE(s.predictions.at("cccae").allFinite());
        }
    }
    EXPECT_GE(cccae, 1);
    EXPECT_LE(cccae, 2);
    EXPECT_GE(regression, 1);
    EXPECT_LE(regression, 2);
}

TEST(Retrain, DataAreCutFromTheExperimentFolderLikeTheExperiment) {
    TempDir dir;
    Signal wav;
    wav.rate = 16000;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (int i = 0; i < 3 * 16000; ++i) wav.samples.push_back(u(rng));
    writeWav(dir.file("take.wav"), wav);
    // 3 s of audio → 300 frames; the experiment used 280: train 200, valid 40, test 40.
    auto csv = [&](const std::string& name, int from, int n) {
        std::ostringstream s;
        s << "time,rx,ry,rz,speaking,take\n";
        for (int i = 0; i < n; ++i) s << (from + i) / 100.0 << "," << 0.01 * i << ",0.02,-0.01," << (i % 3 ? 1 : 0) << ",0\n";
        writeFile(dir.file(name), s.str());
    };
    csv("groundtruth_train.csv", 0, 200);
    csv("groundtruth_valid.csv", 200, 40);
    csv("groundtruth_test.csv", 240, 40);
    writeFile(dir.file("config.json"), "{\"seed\": 1}\n");

    // Without take audio anywhere: the message says where it looked.
    try {
        loadRetrainData(dir.path());
        FAIL() << "no error without take audio";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("config.json"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("log.txt"), std::string::npos) << e.what();
    }
    // The experiment's log names it.
    writeFile(dir.file("log.txt"), "headmotion experiment\ntake 0: " + dir.file("take.wav") + " + x.bvh: audio 3.00 s, motion 2.80 s\n"
                                   "take 0: 280 frames (2.8 s), 66.0 % speaking (VAD)\n");
    const RetrainData d = loadRetrainData(dir.path());
    ASSERT_EQ(d.pieces.size(), 3u);
    const Eigen::MatrixXf wave = waveformFrames(loadSpeech(dir.file("take.wav")).analysis);
    const Eigen::Index starts[3] = {0, 200, 240}, lengths[3] = {200, 40, 40};
    for (int s = 0; s < 3; ++s) {
        EXPECT_EQ(d.pieces[std::size_t(s)].split, s);
        EXPECT_EQ(d.pieces[std::size_t(s)].start, starts[s]);
        ASSERT_EQ(d.pieces[std::size_t(s)].waveform.cols(), lengths[s]);
        EXPECT_TRUE(d.pieces[std::size_t(s)].waveform == wave.middleCols(starts[s], lengths[s]));
    }
    EXPECT_EQ(d.pieces[0].speaking[0], 0);
    EXPECT_EQ(d.pieces[0].speaking[1], 1);
    EXPECT_NEAR(d.pieces[0].motion(0, 10), 0.1f, 1e-6f);

    // config.json "takes" wins over the log; audio too short for the motion is named.
    Signal shortWav = wav;
    shortWav.samples.resize(16000);
    writeWav(dir.file("short.wav"), shortWav);
    writeFile(dir.file("config.json"), "{\"takes\": [{\"audio\": \"short.wav\", \"motion\": \"x.bvh\"}]}\n");
    try {
        loadRetrainData(dir.path());
        FAIL() << "no error for audio shorter than the motion";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("short.wav"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not the take's audio"), std::string::npos) << e.what();
    }
    // The experiment's own record: "data": {"takes": [...]}.
    writeFile(dir.file("config.json"), "{\"seed\": 1, \"data\": {\"split\": \"time:0.7,0.15,0.15\", \"takes\": [{\"audio\": \"" +
                                           dir.file("take.wav") + "\", \"motion\": \"x.bvh\", \"segments\": \"\"}]}}\n");
    EXPECT_EQ(experimentTakeAudio(dir.path()), std::vector<std::string>{dir.file("take.wav")});
    EXPECT_EQ(loadRetrainData(dir.path()).pieces.size(), 3u);
}
