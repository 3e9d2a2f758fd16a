// The streaming path (streaming.h) equals the offline one byte for byte, whatever the blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/models.h"
#include "headmotion/streaming.h"
#include "test_support.h"

using namespace headmotion;

namespace {

// Speech-like test audio at `rate`: voiced bursts (a few harmonics of a gliding F0 under noise),
// pauses of digital silence between them, 16-bit-quantised as a WAV would be.
std::vector<float> talk(int rate, double seconds, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    std::vector<float> x(std::size_t(seconds * rate), 0.0f);
    double phase = 0;
    std::size_t i = 0;
    while (i < x.size()) {
        const std::size_t burst = std::size_t(rate * (0.15 + 0.4 * double(rng() % 1000) / 1000.0));
        const double f0 = 90 + double(rng() % 150);
        for (std::size_t j = 0; j < burst && i < x.size(); ++j, ++i) {
            const double env = std::sin(3.14159265 * double(j) / double(burst));
            phase += 2 * 3.14159265 * f0 * (1.0 + 0.2 * double(j) / double(burst)) / rate;
            const double v = 0.3 * std::sin(phase) + 0.15 * std::sin(2 * phase) + 0.08 * std::sin(3 * phase) + 0.05 * noise(rng);
            x[i] = float(std::lround(env * v * 32767.0)) / 32768.0f;
        }
        i += std::size_t(rate * 0.05 * double(rng() % 6));  // silence
    }
    return x;
}

// Random block sizes, 1 .. maxBlock samples.
template <class F>
void inBlocks(const std::vector<float>& x, uint64_t seed, std::size_t maxBlock, F push) {
    std::mt19937_64 rng(seed);
    for (std::size_t at = 0; at < x.size();) {
        const std::size_t n = std::min(x.size() - at, std::size_t(1 + rng() % maxBlock));
        push(x.data() + at, n);
        at += n;
    }
}

bool sameBytes(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(float) * std::size_t(a.size())) == 0;
}

Signal mono(std::vector<float> x, int rate) {
    Signal s;
    s.samples = std::move(x);
    s.rate = rate;
    return s;
}

// A small set trained for an epoch or two on 4 s of test audio with a planted motion (the head
// nods with the smoothed energy), built once: every test streams other audio through it.
const ModelSet& tinyModels() {
    static const ModelSet set = [] {
        const Signal a = resample(mono(talk(16000, 4.0, 99), 16000), kAnalysisRate);
        const Eigen::MatrixXf w = waveformFrames(a), f = mfcc39(a);
        const Eigen::Index n = f.cols();
        Eigen::MatrixXf motion(3, n);
        float smooth = 0;
        for (Eigen::Index t = 0; t < n; ++t) {
            smooth = 0.9f * smooth + 0.1f * f(12, t);
            motion.col(t) << 0.01f * smooth, 0.05f * std::sin(0.03f * float(t)), -0.005f * smooth;
        }
        const FrameMask all(std::size_t(n), 1);
        ModelSet m;
        CccaeConfig cc;
        cc.encoderHidden = {48};
        cc.bottleneck = 8;
        cc.train = {1, 256, 1, 1, 1e-3};
        WaveformEmbedder e = makeEmbedder(cc, "cccae", 1.0, 7);
        trainEmbedder(e, {{&w, &motion, &all}}, {{&w, &motion, &all}}, cc, 7, {});
        const Eigen::MatrixXf code = e.embed(w);
        m.embedders["cccae"] = e;
        RegressionConfig rc;
        rc.hidden = {40, 24};
        rc.pretrainFrames = 512;
        rc.train = {1, 256, 1, 1, 1e-3};
        for (const auto& [id, x] : {std::pair<std::string, const Eigen::MatrixXf*>{"mfcc", &f}, {"cccae", &code}}) {
            ContextRegressor r = makeRegressor(rc, id, int(x->rows()), id == "mfcc" ? 11 : 12);
            trainRegressor(r, {{x, &motion, &all}}, {{x, &motion, &all}}, rc, 11, {}, "M_" + id);
            m.regressors[id] = r;
        }
        PostFilterConfig pc;
        pc.hidden = {32, 8};
        pc.train = {2, 256, 0, 1, 1e-3};
        m.postfilter = makePostFilter(pc, 13);
        trainPostFilter(m.postfilter, {{&motion, &motion, &all}}, {}, pc, 13, {});
        m.hasPostfilter = true;
        return m;
    }();
    return set;
}

}  // namespace

TEST(Streaming, ResamplerEqualsOfflineInRandomBlocks) {
    for (int rate : {16000, 44100, 48000, 4000, 8000}) {
        const std::vector<float> x = talk(rate, 3.0, 1);
        const Signal offline = resample(mono(x, rate), kAnalysisRate);
        for (std::size_t maxBlock : {std::size_t(7), std::size_t(1000), std::size_t(30000)}) {
            AnalysisResampler r(rate);
            std::vector<float> out;
            inBlocks(x, rate + maxBlock, maxBlock, [&](const float* p, std::size_t n) { r.push(p, n, out); });
            r.flush(out);
            ASSERT_EQ(out.size(), offline.samples.size()) << rate;
            std::size_t first = 0;
            while (first < out.size() && std::memcmp(&out[first], &offline.samples[first], sizeof(float)) == 0) ++first;
            EXPECT_EQ(first, out.size()) << rate << " Hz, blocks up to " << maxBlock << ": first difference at sample "
                                         << first << " of " << out.size();
        }
    }
}

TEST(Streaming, FeaturesEqualOfflineInRandomBlocks) {
    const Signal a = resample(mono(talk(16000, 4.0, 2), 16000), kAnalysisRate);
    FeatureStream::Sets sets;
    sets.fbank = true;
    FeatureStream s(sets);
    std::vector<FeatureFrame> frames;
    inBlocks(a.samples, 5, 300, [&](const float* p, std::size_t n) {
        auto f = s.push(p, n);
        frames.insert(frames.end(), f.begin(), f.end());
    });
    auto tail = s.flush();
    frames.insert(frames.end(), tail.begin(), tail.end());
    const Eigen::MatrixXf w = waveformFrames(a), m = mfcc39(a), fb = fbank27(a);
    const std::vector<double> e = frameEnergyDb(a, kFrameRate, w.cols());
    ASSERT_EQ(long(frames.size()), w.cols());
    Eigen::MatrixXf sw(w.rows(), w.cols()), sm(m.rows(), m.cols()), sf(fb.rows(), fb.cols());
    for (std::size_t t = 0; t < frames.size(); ++t) {
        ASSERT_EQ(frames[t].index, long(t));
        sw.col(Eigen::Index(t)) = frames[t].waveform;
        sm.col(Eigen::Index(t)) = frames[t].mfcc39;
        sf.col(Eigen::Index(t)) = frames[t].fbank27;
        EXPECT_EQ(frames[t].energyDb, e[t]) << t;
    }
    EXPECT_TRUE(sameBytes(sw, w));
    EXPECT_TRUE(sameBytes(sm, m));
    EXPECT_TRUE(sameBytes(sf, fb));
}

namespace {
// Streams x through every system of `models` and compares with predictMotion.
void expectStreamEqualsOffline(const ModelSet& models, const std::vector<float>& x, int rate, std::size_t maxBlock,
                               const std::string& what) {
    {
        const Signal a = resample(mono(x, rate), kAnalysisRate);
        StreamOptions o;
        o.systems = {"mfcc", "cccae", "mfcc_pf", "cccae_pf"};
        MotionStream s(models, rate, o);
        std::vector<StreamFrame> frames;
        inBlocks(x, rate + x.size(), maxBlock, [&](const float* p, std::size_t n) {
            auto f = s.push(p, n);
            frames.insert(frames.end(), f.begin(), f.end());
        });
        auto tail = s.flush();
        frames.insert(frames.end(), tail.begin(), tail.end());
        for (std::size_t k = 0; k < o.systems.size(); ++k) {
            const bool pf = o.systems[k].find("_pf") != std::string::npos;
            const Eigen::MatrixXf off = predictMotion(models, o.systems[k].substr(0, o.systems[k].find('_')), a, pf);
            ASSERT_EQ(long(frames.size()), off.cols());
            Eigen::MatrixXf got(3, off.cols());
            for (std::size_t t = 0; t < frames.size(); ++t) got.col(Eigen::Index(t)) = frames[t].rotation[k];
            EXPECT_TRUE(sameBytes(got, off)) << o.systems[k] << " at " << rate << " Hz, " << what << ": max diff "
                                             << (got - off).cwiseAbs().maxCoeff();
        }
    }
}
}  // namespace

TEST(Streaming, PredictionsEqualPredictMotion) {
    for (int rate : {16000, 44100, 48000}) {
        const std::vector<float> x = talk(rate, 3.0, 3);
        const ModelSet& models = tinyModels();
        expectStreamEqualsOffline(models, x, rate, 2000, "3 s");
    }
}

// Take lengths where the offline products end differently: n % 4 = 1, 2, 3, a last pass of
// 1..3 columns (65, 66, 67 frames: Mlp passes of 64 + 1..3), takes shorter than the
// post-filter's window or than one group, and longer than one Mlp::predict chunk.
TEST(Streaming, PredictionsEqualPredictMotionAtEveryTakeLength) {
    const int rate = 16000;
    const std::vector<float> x = talk(rate, 11.0, 4);
    const ModelSet& models = tinyModels();
    for (long frames : {1L, 2L, 3L, 5L, 49L, 51L, 65L, 66L, 67L, 1027L}) {
        // frames * 40 analysis samples = frames * 160 at 16 kHz, a few samples less so that the
        // frame count is exact.
        const std::vector<float> piece(x.begin() + 3000, x.begin() + 3000 + frames * 160 - 7);
        expectStreamEqualsOffline(models, piece, rate, frames > 200 ? 3000 : 97, std::to_string(frames) + " frames");
    }
}

// The same through a WAV file: 16-bit, as a recorder writes it, read by loadSpeech offline.
TEST(Streaming, WavFileStreamedEqualsLoadSpeech) {
    test::TempDir dir;
    for (int rate : {16000, 48000}) {
        const std::string wav = dir.path() + "/talk" + std::to_string(rate) + ".wav";
        writeWav(wav, mono(talk(rate, 2.5, 5), rate));
        const SpeechAudio offline = loadSpeech(wav);
        const Signal device = readAudio(wav);
        AnalysisResampler r(device.rate);
        std::vector<float> out;
        inBlocks(device.samples, 9, 4096, [&](const float* p, std::size_t n) { r.push(p, n, out); });
        r.flush(out);
        ASSERT_EQ(out.size(), offline.analysis.samples.size());
        EXPECT_EQ(std::memcmp(out.data(), offline.analysis.samples.data(), out.size() * sizeof(float)), 0) << rate;
        const ModelSet& models = tinyModels();
        expectStreamEqualsOffline(models, device.samples, device.rate, 4096, wav);
    }
}

TEST(Streaming, BadInputIsRefusedWithAClearMessage) {
    for (int rate : {0, -16000, 1, 999, kMaxStreamRate + 1, 2147483647}) {
        const std::string e = test::inputErrorOf([&] { AnalysisResampler r(rate); });
        EXPECT_NE(e.find("sample rate"), std::string::npos) << e;
        EXPECT_NE(e.find(std::to_string(rate)), std::string::npos) << e;
    }
    const std::vector<float> x = talk(16000, 0.5, 6);
    const ModelSet& models = tinyModels();
    EXPECT_NE(test::inputErrorOf([&] { MotionStream s(models, 0); }).find("sample rate"), std::string::npos);
    // A NaN or Inf anywhere in a block refuses the whole block, naming the sample, and leaves
    // the stream as it was: the rest of the take still equals offline.
    MotionStream s(models, 16000, StreamOptions{.systems = {"mfcc"}});
    std::vector<StreamFrame> frames;
    auto f = s.push(x.data(), 1000);
    frames.insert(frames.end(), f.begin(), f.end());
    std::vector<float> bad(x.begin() + 1000, x.begin() + 2000);
    bad[17] = std::nanf("");
    std::string e = test::inputErrorOf([&] { s.push(bad.data(), bad.size()); });
    EXPECT_NE(e.find("sample 1017"), std::string::npos) << e;
    bad[17] = INFINITY;
    e = test::inputErrorOf([&] { s.push(bad.data(), bad.size()); });
    EXPECT_NE(e.find("not a finite number"), std::string::npos) << e;
    f = s.push(x.data() + 1000, x.size() - 1000);
    frames.insert(frames.end(), f.begin(), f.end());
    f = s.flush();
    frames.insert(frames.end(), f.begin(), f.end());
    const Eigen::MatrixXf off = predictMotion(models, "mfcc", resample(mono(x, 16000), kAnalysisRate), false);
    ASSERT_EQ(long(frames.size()), off.cols());
    for (std::size_t t = 0; t < frames.size(); ++t)
        ASSERT_EQ(std::memcmp(frames[t].rotation[0].data(), off.col(Eigen::Index(t)).data(), 3 * sizeof(float)), 0) << t;
    // Empty blocks are nothing.
    MotionStream empty(models, 16000, StreamOptions{.systems = {"mfcc"}});
    EXPECT_TRUE(empty.push(nullptr, 0).empty());
    EXPECT_TRUE(empty.flush().empty());
    // Unknown systems and look-aheads beyond the context.
    EXPECT_THROW(MotionStream(models, 16000, StreamOptions{.systems = {"nope"}}), UsageError);
    EXPECT_THROW(MotionStream(models, 16000, StreamOptions{.systems = {"ae"}}), UsageError);
    EXPECT_THROW(MotionStream(models, 16000, StreamOptions{.systems = {"mfcc"}, .lookahead = 26}), std::invalid_argument);
}

namespace {
// Frame by frame, in blocks of 32 samples: each frame comes out when frameNeedsInputUntil says;
// an impulse first changes the frame frameDependsOnInputBefore says.
void expectDelaysAsReported(const ModelSet& models, const std::vector<float>& x, int rate, const StreamOptions& o,
                            const std::string& what) {
    MotionStream s(models, rate, o);
    std::vector<StreamFrame> base;
    std::vector<long> emittedAt;
    for (std::size_t at = 0; at < x.size(); at += 32) {
        const std::size_t n = std::min<std::size_t>(32, x.size() - at);
        for (auto& f : s.push(x.data() + at, n)) {
            base.push_back(f);
            emittedAt.push_back(long(at + n));
        }
    }
    for (auto& f : s.flush()) base.push_back(f);
    for (std::size_t t = 0; t < emittedAt.size(); ++t) {
        const long need = s.frameNeedsInputUntil(long(t));
        // delays() adds up to the same wait, to within an analysis sample.
        ASSERT_NEAR(double(need) / rate, double(t) / kFrameRate + s.delays().totalSeconds(),
                    1.0 / kAnalysisRate + 1.0 / rate)
            << what << ", frame " << t;
        // Emitted in the block that brought sample `need` (libsamplerate: a few more).
        ASSERT_GE(emittedAt[t], need) << what << ", frame " << t;
        ASSERT_LT(emittedAt[t], need + 32 + 4) << what << ", frame " << t;
    }
    for (const long k : {long(rate * 1.0), long(rate * 1.2) + 7}) {
        std::vector<float> y = x;
        y[std::size_t(k)] += 0.9f;
        MotionStream s2(models, rate, o);
        std::vector<StreamFrame> hit = s2.push(y.data(), y.size());
        for (auto& f : s2.flush()) hit.push_back(f);
        ASSERT_EQ(hit.size(), base.size());
        std::size_t first = 0;
        while (first < hit.size() && hit[first].rotation == base[first].rotation &&
               hit[first].energyDb == base[first].energyDb)
            ++first;
        ASSERT_LT(first, hit.size()) << what;
        long stated = 0;
        while (s.frameDependsOnInputBefore(stated) <= k) ++stated;
        // Never earlier than stated; later by at most a frame (the filter's outermost taps).
        EXPECT_GE(long(first), stated) << what << ", impulse at " << k;
        EXPECT_LE(long(first), stated + 1) << what << ", impulse at " << k;
    }
}
}  // namespace

TEST(Streaming, ReportedDelaysAreTheOnesObserved) {
    const int rate = 16000;
    const std::vector<float> x = talk(rate, 1.5, 7);
    ModelSet models = tinyModels();
    for (const std::string system : {"mfcc", "cccae", "cccae_pf"})
        for (int lookahead : {kPaperLookahead, 10, 0})
            expectDelaysAsReported(models, x, rate, StreamOptions{.systems = {system}, .lookahead = lookahead},
                                   system + ", look-ahead " + std::to_string(lookahead));
    expectDelaysAsReported(models, x, rate, StreamOptions{.systems = {"mfcc", "cccae_pf"}}, "mfcc and cccae_pf");
    models.postfilter.hop = 3;
    expectDelaysAsReported(models, x, rate, StreamOptions{.systems = {"mfcc_pf"}}, "mfcc_pf, hop 3");
}

TEST(Streaming, ReportedDelaysAreTheOnesObservedAtOtherRates) {
    for (int rate : {44100, 4000}) {
        const std::vector<float> x = talk(rate, 1.5, 7);
        for (const std::string system : {"mfcc", "cccae_pf"})
            for (int lookahead : {kPaperLookahead, 0})
                expectDelaysAsReported(tinyModels(), x, rate, StreamOptions{.systems = {system}, .lookahead = lookahead},
                                       system + " at " + std::to_string(rate) + " Hz, look-ahead " + std::to_string(lookahead));
    }
}

// A post-filter applied every 3 frames: its last window (ending at the take's end) is off the
// grid, so the stream keeps its last frames until the end.
TEST(Streaming, PostFilterWithAHopEqualsOffline) {
    const int rate = 16000;
    const std::vector<float> x = talk(rate, 3.0, 9);
    ModelSet models = tinyModels();
    models.postfilter.hop = 3;
    for (long frames : {49L, 50L, 51L, 53L, 130L, 250L}) {
        const std::vector<float> piece(x.begin() + 1000, x.begin() + 1000 + frames * 160 - 3);
        expectStreamEqualsOffline(models, piece, rate, 211, std::to_string(frames) + " frames, hop 3");
    }
}

// The shorter look-ahead: predictWithLookahead is the stream's output; at the full context it
// is ContextRegressor::predict, shorter it is not (a different model).
TEST(Streaming, ShorterLookaheadIsTheStreamsOutputAndNotThePapersModel) {
    const std::vector<float> x = talk(16000, 2.0, 8);
    const Signal a = resample(mono(x, 16000), kAnalysisRate);
    const ModelSet& models = tinyModels();
    const ContextRegressor& reg = models.regressors.at("mfcc");
    const Eigen::MatrixXf f = mfcc39(a);
    EXPECT_TRUE(sameBytes(predictWithLookahead(reg, f, reg.context), reg.predict(f)));
    EXPECT_TRUE(sameBytes(predictWithLookahead(reg, f, kPaperLookahead), reg.predict(f)));
    for (int lookahead : {15, 5, 0}) {
        const Eigen::MatrixXf off = predictWithLookahead(reg, f, lookahead);
        EXPECT_FALSE(sameBytes(off, reg.predict(f))) << lookahead;
        MotionStream s(models, 16000, StreamOptions{.systems = {"mfcc"}, .lookahead = lookahead});
        std::vector<StreamFrame> frames;
        inBlocks(x, 10 + lookahead, 500, [&](const float* p, std::size_t n) {
            for (auto& fr : s.push(p, n)) frames.push_back(fr);
        });
        for (auto& fr : s.flush()) frames.push_back(fr);
        ASSERT_EQ(long(frames.size()), off.cols());
        Eigen::MatrixXf got(3, off.cols());
        for (std::size_t t = 0; t < frames.size(); ++t) got.col(Eigen::Index(t)) = frames[t].rotation[0];
        EXPECT_TRUE(sameBytes(got, off)) << lookahead;
        EXPECT_EQ(s.delays().lookaheadFrames, lookahead);
    }
}
