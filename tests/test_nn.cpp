// The neural-network engine: gradients against finite differences, training behaviour,
// reproducibility, errors, the model file and the .npz export.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/model_file.h"
#include "headmotion/nn.h"
#include "headmotion/seed.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::nn;
using headmotion::test::TempDir;

namespace {

Eigen::MatrixXd randomMatrix(Eigen::Index r, Eigen::Index c, std::uint64_t seed, double scale = 1.0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, scale);
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
    return m;
}

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    const double scale = std::max({a.norm(), b.norm(), 1e-12});
    return (a - b).norm() / scale;
}

// Loss = Σ R ⊙ MSE-free projection, or MSE against a target: both give a non-trivial dL/dOut.
struct Objective {
    Eigen::MatrixXd target;
    double operator()(const Eigen::MatrixXd& out, Eigen::MatrixXd* grad) const {
        return mseLoss<double>(out, target, grad);
    }
};

double lossOf(const MlpD& net, const Eigen::MatrixXd& x, const Objective& obj) {
    MlpPass<double> pass(net, int(x.cols()), 1);
    Eigen::MatrixXd out = pass.forward(x);
    return obj(out, nullptr);
}

// Central differences over every parameter and every input element; returns the worst
// relative error among weight, bias and input gradients.
double gradientCheck(MlpD net, const Eigen::MatrixXd& x, const Objective& obj, int threads) {
    MlpPass<double> pass(net, int(x.cols()), threads);
    Eigen::MatrixXd out = pass.forward(x);
    Eigen::MatrixXd dOut;
    obj(out, &dOut);
    MlpGradients<double> g;
    Eigen::MatrixXd dInput;
    pass.backward(dOut, g, &dInput);

    const double h = 1e-6;
    double worst = 0;
    for (std::size_t l = 0; l < net.layers.size(); ++l) {
        auto numeric = [&](auto& param) {
            Eigen::MatrixXd num(param.rows(), param.cols());
            for (Eigen::Index i = 0; i < param.size(); ++i) {
                const double keep = param.data()[i];
                param.data()[i] = keep + h;
                const double up = lossOf(net, x, obj);
                param.data()[i] = keep - h;
                const double down = lossOf(net, x, obj);
                param.data()[i] = keep;
                num.data()[i] = (up - down) / (2 * h);
            }
            return num;
        };
        worst = std::max(worst, relativeError(g.weight[l], numeric(net.layers[l].weight)));
        worst = std::max(worst, relativeError(g.bias[l], numeric(net.layers[l].bias)));
    }
    Eigen::MatrixXd xv = x, numInput(x.rows(), x.cols());
    for (Eigen::Index i = 0; i < xv.size(); ++i) {
        const double keep = xv.data()[i];
        xv.data()[i] = keep + h;
        const double up = lossOf(net, xv, obj);
        xv.data()[i] = keep - h;
        const double down = lossOf(net, xv, obj);
        xv.data()[i] = keep;
        numInput.data()[i] = (up - down) / (2 * h);
    }
    return std::max(worst, relativeError(dInput, numInput));
}

std::string weightBytes(const Mlp& net) {
    std::string s;
    for (const auto& l : net.layers) {
        s.append(reinterpret_cast<const char*>(l.weight.data()), std::size_t(l.weight.size()) * 4);
        s.append(reinterpret_cast<const char*>(l.bias.data()), std::size_t(l.bias.size()) * 4);
    }
    return s;
}

// A smooth target function of 3 inputs.
void makeFunctionData(Eigen::Index n, std::uint64_t seed, Eigen::MatrixXf& x, Eigen::MatrixXf& y) {
    x = (randomMatrix(3, n, seed)).cast<float>();
    y.resize(1, n);
    for (Eigen::Index j = 0; j < n; ++j)
        y(0, j) = std::sin(x(0, j)) + 0.5f * x(1, j) * x(2, j) - 0.3f * x(2, j);
}

}  // namespace

TEST(NnGradient, DenseLayerEachActivationMatchesFiniteDifferences) {
    for (Activation a : {Activation::Linear, Activation::Tanh, Activation::Relu, Activation::Sigmoid}) {
        MlpD net({{5, 4}, {a}}, 7);
        net.layers[0].bias = randomMatrix(4, 1, 8, 0.3);
        const Eigen::MatrixXd x = randomMatrix(5, 9, 9);
        const Objective obj{randomMatrix(4, 9, 10)};
        EXPECT_LT(gradientCheck(net, x, obj, 1), 1e-5) << activationName(a);
    }
}

TEST(NnGradient, MseLossMatchesFiniteDifferences) {
    const Eigen::MatrixXd target = randomMatrix(3, 7, 1);
    Eigen::MatrixXd pred = randomMatrix(3, 7, 2), grad, num(3, 7);
    const double value = mseLoss<double>(pred, target, &grad);
    EXPECT_NEAR(value, (pred - target).squaredNorm() / 21.0, 1e-12);
    const double h = 1e-6;
    for (Eigen::Index i = 0; i < pred.size(); ++i) {
        const double keep = pred.data()[i];
        pred.data()[i] = keep + h;
        const double up = mseLoss<double>(pred, target);
        pred.data()[i] = keep - h;
        const double down = mseLoss<double>(pred, target);
        pred.data()[i] = keep;
        num.data()[i] = (up - down) / (2 * h);
    }
    EXPECT_LT(relativeError(grad, num), 1e-5);
}

TEST(NnGradient, WholeMlpMatchesFiniteDifferences) {
    MlpD net({{6, 9, 8, 7, 3}, {Activation::Tanh, Activation::Relu, Activation::Sigmoid, Activation::Linear}}, 11);
    for (auto& l : net.layers) l.bias = randomMatrix(l.outputSize(), 1, 12, 0.2);
    const Eigen::MatrixXd x = randomMatrix(6, 40, 13);
    const Objective obj{randomMatrix(3, 40, 14)};
    EXPECT_LT(gradientCheck(net, x, obj, 1), 1e-5);
}

TEST(NnGradient, ThreadedAndFloatPassesAgreeWithTheSingleThreadedDoublePass) {
    // 256 frames × ~4600 weights: enough work for the two-thread split of columns and rows.
    Mlp net({{20, 64, 48, 5}, {Activation::Tanh, Activation::Relu, Activation::Linear}}, 3);
    const MlpD netD = net.cast<double>();
    const Eigen::MatrixXd x = randomMatrix(20, 256, 4);
    const Eigen::MatrixXd dOut = randomMatrix(5, 256, 5);
    MlpPass<float> pf(net, 256, 2);
    MlpPass<double> pd(netD, 256, 1), pd2(netD, 256, 2);
    {
        MlpGradients<double> g1, g2;
        Eigen::MatrixXd dx1, dx2;
        Eigen::MatrixXd out1 = pd.forward(x), out2 = pd2.forward(x);
        EXPECT_LT(relativeError(out1, out2), 1e-13);
        pd.backward(dOut, g1, &dx1);
        pd2.backward(dOut, g2, &dx2);
        for (std::size_t l = 0; l < net.layers.size(); ++l) {
            EXPECT_LT(relativeError(g1.weight[l], g2.weight[l]), 1e-13) << l;
            EXPECT_LT(relativeError(g1.bias[l], g2.bias[l]), 1e-13) << l;
        }
        EXPECT_LT(relativeError(dx1, dx2), 1e-13);
    }
    const Eigen::MatrixXf xf = x.cast<float>();
    Eigen::MatrixXd outF = pf.forward(xf).cast<double>();
    Eigen::MatrixXd outD = pd.forward(x);
    EXPECT_LT(relativeError(outF, outD), 1e-5);
    MlpGradients<float> gf;
    MlpGradients<double> gd;
    Eigen::MatrixXf dxf;
    Eigen::MatrixXd dxd;
    pf.backward(dOut.cast<float>(), gf, &dxf);
    pd.backward(dOut, gd, &dxd);
    for (std::size_t l = 0; l < net.layers.size(); ++l) {
        EXPECT_LT(relativeError(gf.weight[l].cast<double>(), gd.weight[l]), 1e-4) << l;
        EXPECT_LT(relativeError(gf.bias[l].cast<double>(), gd.bias[l]), 1e-4) << l;
    }
    EXPECT_LT(relativeError(dxf.cast<double>(), dxd), 1e-4);
    // predict() in chunks gives the same as one forward pass up to rounding.
    EXPECT_LT(relativeError(net.predict(xf, 2).cast<double>(), outD), 1e-5);
}

TEST(NnInit, XavierAndHeScalesAndSeededDeterminism) {
    Mlp tanhNet({{400, 300}, {Activation::Tanh}}, 5), reluNet({{400, 300}, {Activation::Relu}}, 5);
    const double xavierBound = std::sqrt(6.0 / 700.0);
    EXPECT_LE(tanhNet.layers[0].weight.cwiseAbs().maxCoeff(), xavierBound);
    // Uniform(±a) has variance a²/3; He-normal has variance 2/in.
    const double varTanh = tanhNet.layers[0].weight.squaredNorm() / 120000.0;
    const double varRelu = reluNet.layers[0].weight.squaredNorm() / 120000.0;
    EXPECT_NEAR(varTanh, xavierBound * xavierBound / 3, 0.03 * xavierBound * xavierBound / 3);
    EXPECT_NEAR(varRelu, 2.0 / 400, 0.03 * 2.0 / 400);
    EXPECT_EQ(weightBytes(Mlp({{400, 300}, {Activation::Tanh}}, 5)), weightBytes(tanhNet));
    EXPECT_NE(weightBytes(Mlp({{400, 300}, {Activation::Tanh}}, 6)), weightBytes(tanhNet));
}

TEST(NnTrain, SmallMlpLearnsAKnownFunction) {
    Eigen::MatrixXf x, y, xv, yv;
    makeFunctionData(3000, 21, x, y);
    makeFunctionData(500, 22, xv, yv);
    Mlp net({{3, 32, 32, 1}, {Activation::Tanh, Activation::Tanh, Activation::Linear}}, 1);
    const double before = evaluateMse(net, xv, yv);
    TrainOptions opt;
    opt.modelName = "fn";
    opt.maxEpochs = 150;
    opt.batchSize = 64;
    opt.patience = 20;
    opt.adam.learningRate = 3e-3;
    opt.threads = 2;
    int reports = 0;
    opt.onEpoch = [&](const EpochReport& r) {
        ++reports;
        EXPECT_EQ(r.modelName, "fn");
        EXPECT_TRUE(std::isfinite(r.trainLoss) && std::isfinite(r.validLoss));
    };
    TrainResult r = trainRegression(net, x, y, &xv, &yv, opt);
    const double after = evaluateMse(net, xv, yv);
    EXPECT_GT(before, 0.3);
    EXPECT_LT(after, 0.01) << "before " << before;
    EXPECT_EQ(reports, r.epochs);
    EXPECT_NEAR(after, r.bestValidLoss, 1e-6);  // the net holds the best epoch's weights
}

TEST(NnTrain, EarlyStoppingRestoresTheBestWeights) {
    Eigen::MatrixXf x, y;
    makeFunctionData(256, 3, x, y);
    Mlp net({{3, 8, 1}, {Activation::Tanh, Activation::Linear}}, 2);
    MlpPass<float> pass(net, 64, 1);
    Eigen::MatrixXf xb(3, 64), yb(1, 64), d;
    // Validation losses scripted to be best at epoch 3, then worse: patience 2 stops at epoch 5.
    const std::vector<double> script = {5, 4, 1, 2, 3, 0.5, 0.1};
    std::vector<std::string> weightsAtEpoch;
    TrainingProblem p;
    p.nets = {&net};
    p.trainFrames = x.cols();
    p.batchStep = [&](const std::vector<Eigen::Index>& b, std::vector<MlpGradients<float>>& g) {
        gatherColumns(x, b, xb);
        gatherColumns(y, b, yb);
        const Eigen::Index n = Eigen::Index(b.size());
        const double loss = mseLoss<float>(pass.forward(xb, 0, n), yb.leftCols(n), &d);
        pass.backward(d, g[0]);
        return loss;
    };
    p.validationLoss = [&] {
        weightsAtEpoch.push_back(weightBytes(net));
        return script[weightsAtEpoch.size() - 1];
    };
    TrainOptions opt;
    opt.maxEpochs = 7;
    opt.batchSize = 64;
    opt.patience = 2;
    opt.adam.learningRate = 1e-2;
    TrainResult r = train(p, opt);
    EXPECT_TRUE(r.stoppedEarly);
    EXPECT_EQ(r.epochs, 5);
    EXPECT_EQ(r.bestEpoch, 3);
    EXPECT_DOUBLE_EQ(r.bestValidLoss, 1.0);
    ASSERT_EQ(weightsAtEpoch.size(), 5u);
    EXPECT_NE(weightsAtEpoch[2], weightsAtEpoch[4]);
    EXPECT_EQ(weightBytes(net), weightsAtEpoch[2]);
}

TEST(NnTrain, SameSeedAndThreadsGiveBitIdenticalWeightsAndOutputs) {
    Eigen::MatrixXf x, y;
    makeFunctionData(2000, 31, x, y);
    // Wide enough that both threads take part in every GEMM.
    auto run = [&](std::uint64_t seed) {
        Mlp net({{3, 96, 64, 1}, {Activation::Tanh, Activation::Relu, Activation::Linear}}, seed);
        TrainOptions opt;
        opt.maxEpochs = 3;
        opt.batchSize = 256;  // enough work per batch for both threads to take part
        opt.seed = seed;
        opt.threads = 2;
        trainRegression(net, x, y, nullptr, nullptr, opt);
        Eigen::MatrixXf out = net.predict(x, 2);
        return weightBytes(net) + std::string(reinterpret_cast<const char*>(out.data()), std::size_t(out.size()) * 4);
    };
    const std::string a = run(1), b = run(1), c = run(2);
    EXPECT_TRUE(a == b) << "two runs with the same seed differ";
    EXPECT_FALSE(a == c);
}

TEST(NnTrain, OneEpochGivesIdenticalWeightsAtOneTwoAndFourThreads) {
    // Sizes that give every split a remainder: 300 frames a batch (column chunks 80, 80, 80, 60),
    // layers of 100 and 700 units (row chunks 32, 32, 32, 4 and 176, 176, 176, 172) and over 2^16
    // parameters (Adam in element chunks).
    Eigen::MatrixXf x, y;
    makeFunctionData(1500, 32, x, y);
    auto regression = [&](int threads) {
        Mlp net({{3, 100, 700, 1}, {Activation::Tanh, Activation::Relu, Activation::Linear}}, 7);
        TrainOptions opt;
        opt.maxEpochs = 1;
        opt.batchSize = 300;
        opt.seed = 7;
        opt.threads = threads;
        trainRegression(net, x, y, nullptr, nullptr, opt);
        Eigen::MatrixXf out = net.predict(x, threads);
        return weightBytes(net) + std::string(reinterpret_cast<const char*>(out.data()), std::size_t(out.size()) * 4);
    };
    const Eigen::MatrixXf wave = randomMatrix(100, 1300, 33).cast<float>();
    auto autoencoder = [&](int threads) {
        Autoencoder ae = makeAutoencoder({100, 300, 30}, Activation::Tanh, Activation::Linear, Activation::Linear, 8);
        TrainOptions opt;
        opt.maxEpochs = 1;
        opt.batchSize = 300;
        opt.seed = 8;
        opt.threads = threads;
        trainAutoencoder(ae, wave, nullptr, opt, 0.1);
        return weightBytes(ae.encoder) + weightBytes(ae.decoder);
    };
    const std::string r1 = regression(1), a1 = autoencoder(1);
    for (int threads : {2, 4}) {
        EXPECT_TRUE(regression(threads) == r1) << "regression weights at " << threads << " threads differ from 1 thread";
        EXPECT_TRUE(autoencoder(threads) == a1) << "autoencoder weights at " << threads << " threads differ from 1 thread";
    }
}

TEST(NnTrain, NanInTheLossNamesModelEpochAndBatch) {
    Eigen::MatrixXf x, y;
    makeFunctionData(300, 41, x, y);
    x(1, 123) = std::numeric_limits<float>::quiet_NaN();
    Mlp net({{3, 8, 1}, {Activation::Tanh, Activation::Linear}}, 1);
    TrainOptions opt;
    opt.modelName = "M_MFCC";
    opt.batchSize = 100;
    try {
        trainRegression(net, x, y, nullptr, nullptr, opt);
        FAIL() << "no TrainingError";
    } catch (const TrainingError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("M_MFCC"), std::string::npos) << m;
        EXPECT_NE(m.find("NaN"), std::string::npos) << m;
        EXPECT_NE(m.find("epoch 1,"), std::string::npos) << m;
        EXPECT_NE(m.find("batch "), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }

    // A scripted Inf in the third batch of the second epoch is reported exactly.
    Mlp net2({{3, 4, 1}, {Activation::Tanh, Activation::Linear}}, 1);
    int calls = 0;
    TrainingProblem p;
    p.nets = {&net2};
    p.trainFrames = 500;
    p.batchStep = [&](const std::vector<Eigen::Index>&, std::vector<MlpGradients<float>>& g) {
        g[0] = net2.zeroGradients();
        return ++calls == 5 + 3 ? std::numeric_limits<double>::infinity() : 1.0;
    };
    opt.modelName = "CCCAE";
    try {
        train(p, opt);
        FAIL() << "no TrainingError";
    } catch (const TrainingError& e) {
        EXPECT_NE(std::string(e.what()).find("CCCAE: training loss is +Inf at epoch 2, batch 3 of 5"), std::string::npos)
            << e.what();
    }
}

TEST(NnTrain, CancelFlagStopsBetweenBatches) {
    Eigen::MatrixXf x, y;
    makeFunctionData(1000, 51, x, y);
    Mlp net({{3, 8, 1}, {Activation::Tanh, Activation::Linear}}, 1);
    std::atomic<bool> cancel{false};
    TrainOptions opt;
    opt.maxEpochs = 50;
    opt.batchSize = 100;
    opt.cancel = &cancel;
    opt.onEpoch = [&](const EpochReport& r) {
        if (r.epoch == 2) cancel = true;
    };
    TrainResult r = trainRegression(net, x, y, &x, &y, opt);
    EXPECT_TRUE(r.cancelled);
    EXPECT_EQ(r.epochs, 2);
    EXPECT_EQ(r.history.size(), 2u);
}

TEST(NnAutoencoder, LayerwisePretrainingThenFineTuningReconstructsLowRankData) {
    // 12-d data on a 3-d subspace: a 12-8-3 autoencoder can reconstruct it almost exactly.
    const Eigen::MatrixXd mixing = randomMatrix(12, 3, 61);
    const Eigen::MatrixXf x = (mixing * randomMatrix(3, 3000, 62, 0.5)).cast<float>();
    const Eigen::MatrixXf xv = (mixing * randomMatrix(3, 500, 63, 0.5)).cast<float>();
    Autoencoder ae = makeAutoencoder({12, 8, 3}, Activation::Tanh, Activation::Linear, Activation::Linear, 4);
    ASSERT_EQ(ae.decoder.spec().sizes, (std::vector<int>{3, 8, 12}));
    const double variance = double(xv.squaredNorm()) / double(xv.size());
    const double before = mseLoss<float>(ae.reconstruct(xv), xv);
    TrainOptions opt;
    opt.modelName = "ae";
    opt.maxEpochs = 30;
    opt.batchSize = 64;
    opt.adam.learningRate = 3e-3;
    std::vector<std::string> names;
    opt.onEpoch = [&](const EpochReport& r) {
        if (names.empty() || names.back() != r.modelName) names.push_back(r.modelName);
    };
    auto pre = pretrainAutoencoder(ae, x, &xv, opt);
    ASSERT_EQ(pre.size(), 2u);
    EXPECT_EQ(names, (std::vector<std::string>{"ae/layer0", "ae/layer1"}));
    const double afterPretraining = mseLoss<float>(ae.reconstruct(xv), xv);
    opt.maxEpochs = 60;
    trainAutoencoder(ae, x, &xv, opt);
    const double after = mseLoss<float>(ae.reconstruct(xv), xv);
    EXPECT_LT(afterPretraining, 0.5 * before);
    EXPECT_LT(after, afterPretraining);
    EXPECT_LT(after, 0.02 * variance) << "before " << before << " pretrained " << afterPretraining;
}

TEST(NnAutoencoder, DenoisingTrainingKeepsTheCleanTarget) {
    const Eigen::MatrixXd mixing = randomMatrix(10, 2, 71);
    const Eigen::MatrixXf x = (mixing * randomMatrix(2, 2000, 72)).cast<float>();
    Autoencoder ae = makeAutoencoder({10, 16, 4}, Activation::Tanh, Activation::Tanh, Activation::Linear, 1);
    TrainOptions opt;
    opt.maxEpochs = 40;
    opt.batchSize = 64;
    opt.adam.learningRate = 3e-3;
    trainAutoencoder(ae, x, nullptr, opt, 0.3);
    // Noisy inputs are mapped back towards the clean data (better than the identity would do).
    const Eigen::MatrixXf noisy = x + (0.3 * randomMatrix(10, 2000, 73)).cast<float>();
    const double denoised = mseLoss<float>(ae.reconstruct(noisy), x);
    const double untouched = mseLoss<float>(noisy, x);
    EXPECT_LT(denoised, 0.6 * untouched);
}

// ---- model file ---------------------------------------------------------------------------------

namespace {
ModelFile sampleModel() {
    ModelFile m;
    m.nets["encoder"] = Mlp({{4, 5, 2}, {Activation::Tanh, Activation::Sigmoid}}, 1);
    m.nets["decoder"] = Mlp({{2, 3}, {Activation::Relu}}, 2);
    for (auto& [name, net] : m.nets)
        for (auto& l : net.layers) l.bias = randomMatrix(l.outputSize(), 1, 3).cast<float>();
    m.vectors["mean"] = Eigen::VectorXf::LinSpaced(4, -1.5f, 2.5f);
    m.texts["config"] = "{\"alpha\": 1, \"note\": \"σ × 2\"}";
    return m;
}

std::string loadError(const std::string& path) {
    return headmotion::test::inputErrorOf([&] { loadModelFile(path); });
}
}  // namespace

TEST(ModelFile, RoundTripIsExact) {
    TempDir tmp;
    const ModelFile m = sampleModel();
    saveModelFile(tmp.file("m.hmm"), m);
    const ModelFile back = loadModelFile(tmp.file("m.hmm"));
    ASSERT_EQ(back.nets.size(), 2u);
    for (const auto& [name, net] : m.nets) {
        ASSERT_TRUE(back.nets.count(name));
        EXPECT_EQ(weightBytes(back.nets.at(name)), weightBytes(net));
        EXPECT_EQ(back.nets.at(name).spec().activations, net.spec().activations);
    }
    EXPECT_EQ(back.vectors.at("mean"), m.vectors.at("mean"));
    EXPECT_EQ(back.texts.at("config"), m.texts.at("config"));
    EXPECT_EQ(serializeModelFile(back), serializeModelFile(m));
}

TEST(ModelFile, TruncatedForeignAndCorruptFilesGiveOneLineErrors) {
    TempDir tmp;
    const std::string bytes = serializeModelFile(sampleModel());
    const std::string path = tmp.file("m.hmm");
    // Every truncation point: a clear error naming the file and a byte offset, never a crash.
    for (std::size_t len = 0; len < bytes.size(); ++len) {
        std::string e;
        if (len % 97 == 0) {  // through the file API now and then, in memory otherwise (fast)
            test::writeFile(path, bytes.substr(0, len));
            e = loadError(path);
        } else {
            try {
                parseModelFile(bytes.substr(0, len), path);
            } catch (const InputError& err) {
                e = err.what();
            }
        }
        ASSERT_EQ(e.rfind(path + ":", 0), 0u) << "length " << len << ": " << e;
        EXPECT_NE(e.find("byte "), std::string::npos) << e;
        EXPECT_EQ(e.find('\n'), std::string::npos) << e;
        if (len >= 8) {
            EXPECT_NE(e.find("truncated"), std::string::npos) << "length " << len << ": " << e;
        }
    }
    test::writeFile(path, "time,rx,ry,rz\n0,0,0,0\n");
    EXPECT_NE(loadError(path).find("not a headmotion model file"), std::string::npos);

    std::string flipped = bytes;
    flipped[40] ^= 0x10;
    test::writeFile(path, flipped);
    EXPECT_NE(loadError(path).find("checksum mismatch"), std::string::npos) << loadError(path);

    std::string future = bytes;
    future[8] = 2;
    test::writeFile(path, future);
    EXPECT_EQ(loadError(path), path + ":byte 8: model file version 2 is newer than this build reads (version 1): use a newer headmotion");
    std::string zero = bytes;
    zero[8] = 0;
    test::writeFile(path, zero);
    EXPECT_EQ(loadError(path), path + ":byte 8: model file version 0 is not a valid version");

    test::writeFile(path, bytes + "xx");
    EXPECT_NE(loadError(path).find("2 unexpected bytes after the checksum"), std::string::npos);

    EXPECT_NE(loadError(tmp.file("missing.hmm")).find("missing.hmm: no such file"), std::string::npos);
}

TEST(ModelFile, HostileSizesWithAValidChecksumAreRejectedBeforeAllocating) {
    // One net entry declaring a 2^24 × 2^24 layer (1 PB of weights) behind a correct CRC.
    std::string payload;
    auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) payload.push_back(char(v >> (8 * i)));
    };
    u32(1);
    payload.push_back(1);
    u32(1);
    payload += "n";
    u32(1);
    u32(1u << 24);
    u32(1u << 24);
    payload.push_back(1);
    std::string file("HMMODEL\0", 8);
    file += std::string("\x01\x00\x00\x00", 4);
    for (int i = 0; i < 8; ++i) file.push_back(char(std::uint64_t(payload.size()) >> (8 * i)));
    file += payload;
    const std::uint32_t crc = crc32(payload.data(), payload.size());
    for (int i = 0; i < 4; ++i) file.push_back(char(crc >> (8 * i)));
    try {
        parseModelFile(file, "hostile.hmm");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "hostile.hmm:byte 43: truncated: net 'n' layer 0 weights and biases needs 1125899973951488 bytes, "
                  "only 0 left");
    }
}

TEST(ModelFile, Crc32MatchesTheZipStandard) {
    // The check value of CRC-32/ISO-HDLC (zip, zlib, PNG) for "123456789".
    EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
}

TEST(ModelFile, NpzExportLoadsInNumpyWithShapesAndValues) {
    const std::string python = "/usr/bin/python3";
    if (!test::fileExists(python)) GTEST_SKIP() << "no /usr/bin/python3";
    TempDir tmp;
    const ModelFile m = sampleModel();
    exportNpz(tmp.file("m.npz"), m);
    const std::string script = tmp.file("check.py");
    test::writeFile(script,
                    "import sys, zipfile, numpy as np\n"
                    "assert zipfile.ZipFile(sys.argv[1]).testzip() is None\n"
                    "z = np.load(sys.argv[1], allow_pickle=False)\n"
                    "for k in sorted(z.files):\n"
                    "    a = z[k]\n"
                    "    if a.dtype.kind == 'U':\n"
                    "        print(k, a.shape, '|'.join(a.reshape(-1).tolist()))\n"
                    "    else:\n"
                    "        print(k, a.dtype, a.shape, ' '.join(repr(float(v)) for v in a.reshape(-1)))\n");
    const auto r = test::run(python + " " + test::shellQuote(script) + " " + test::shellQuote(tmp.file("m.npz")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::map<std::string, std::string> lines;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) lines[line.substr(0, line.find(' '))] = line;
    ASSERT_EQ(lines.size(), 2u * 2 + 2u * 1 + 2u + 1u + 1u) << r.out;  // weights+biases, activations, mean, config

    // Shapes are (out, in) like torch.nn.Linear.weight; values in C order are W(r, c).
    for (const auto& [name, net] : m.nets) {
        for (std::size_t l = 0; l < net.layers.size(); ++l) {
            const auto& w = net.layers[l].weight;
            std::ostringstream expect;
            expect << name << "." << l << ".weight float32 (" << w.rows() << ", " << w.cols() << ")";
            const std::string& line = lines[name + "." + std::to_string(l) + ".weight"];
            ASSERT_EQ(line.rfind(expect.str(), 0), 0u) << line;
            std::istringstream values(line.substr(expect.str().size()));
            for (Eigen::Index rr = 0; rr < w.rows(); ++rr)
                for (Eigen::Index cc = 0; cc < w.cols(); ++cc) {
                    double v;
                    values >> v;
                    EXPECT_EQ(float(v), w(rr, cc));
                }
        }
    }
    EXPECT_EQ(lines["encoder.activations"], "encoder.activations (2,) tanh|sigmoid");
    {
        const std::string prefix = "mean float32 (4,)";
        const std::string& line = lines["mean"];
        ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
        std::istringstream values(line.substr(prefix.size()));
        for (Eigen::Index i = 0; i < 4; ++i) {
            double v;
            values >> v;
            EXPECT_EQ(float(v), m.vectors.at("mean")(i));
        }
    }
    EXPECT_EQ(lines["config"], "config () " + m.texts.at("config"));
}

// seed.h's generator against an independent implementation of splitmix64 and Lemire's bounded
// draw (Python, arbitrary-precision integers): a seed means these numbers on every platform.
TEST(Seed, RngIsSplitmixFromSeedForAndUniformBelowIsLemires) {
    Rng a(7, 42);
    EXPECT_EQ(a.next(), 0x1622f0efd22b656bull);
    EXPECT_EQ(a.next(), 0x1a7d008328730875ull);
    EXPECT_EQ(a.next(), 0x3ddb8848e19a1dd1ull);
    Rng b(7, 42);
    std::vector<uint64_t> draws;
    for (int i = 0; i < 8; ++i) draws.push_back(b.uniformBelow(10));
    EXPECT_EQ(draws, (std::vector<uint64_t>{0, 1, 2, 7, 1, 9, 0, 0}));
    EXPECT_NE(Rng(7, 43).next(), Rng(7, 42).next()) << "another tag, another stream";
    Rng c(1, 1);
    for (int i = 0; i < 1000; ++i) {
        const double u = c.uniform();
        ASSERT_TRUE(u >= 0.0 && u < 1.0) << u;
    }
    EXPECT_EQ(Rng(1, 1).uniformBelow(0), 0u);
}
