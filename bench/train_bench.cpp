// Training throughput of our engine (frames/s, forward + backward + Adam, batch 512) for the
// CCCAE-sized autoencoder 100-512-256-30-256-512-100 and the 1530-512-512-512-3 tanh
// regression MLP. Prints one line per model: "<name> frames_per_s <x> gflops <y>".
// Usage: train_bench [threads=2] [seconds=5]. Run through bench/train_bench.sh for the
// side-by-side comparison with PyTorch.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "headmotion/nn.h"

using namespace headmotion::nn;

namespace {

Eigen::MatrixXf randomData(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n;
    Eigen::MatrixXf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
    return m;
}

// Multiply-adds per frame for forward + backward (no input gradient for the first layer).
double flopsPerFrame(const std::vector<const Mlp*>& nets) {
    double macs = 0;
    bool first = true;
    for (const Mlp* net : nets)
        for (const auto& l : net->layers) {
            macs += 3.0 * double(l.weight.size());
            if (first) macs -= double(l.weight.size());
            first = false;
        }
    return 2 * macs;
}

struct Timing {
    double framesPerSecond, gflops;
};

template <typename Step>
Timing measure(Step step, double seconds, double flops, int batch) {
    for (int i = 0; i < 5; ++i) step();  // warm-up
    long batches = 0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0;
    while (elapsed < seconds) {
        step();
        ++batches;
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    const double fps = double(batches) * batch / elapsed;
    return {fps, fps * flops / 1e9};
}

}  // namespace

int main(int argc, char** argv) {
    const int threads = argc > 1 ? std::atoi(argv[1]) : 2;
    const double seconds = argc > 2 ? std::atof(argv[2]) : 5.0;
    const int batch = 512;
    const Eigen::Index frames = 16384;

    {   // autoencoder: tanh hidden layers, linear bottleneck and output
        Autoencoder ae = makeAutoencoder({100, 512, 256, 30}, Activation::Tanh, Activation::Linear,
                                         Activation::Linear, 1);
        const Eigen::MatrixXf data = randomData(100, frames, 2);
        MlpPass<float> enc(ae.encoder, batch, threads), dec(ae.decoder, batch, threads);
        Adam adamEnc(ae.encoder), adamDec(ae.decoder);
        MlpGradients<float> gEnc = ae.encoder.zeroGradients(), gDec = ae.decoder.zeroGradients();
        Eigen::MatrixXf xb(100, batch), dOut, dCode;
        std::vector<Eigen::Index> idx(batch);
        std::mt19937_64 rng(3);
        auto step = [&] {
            for (auto& i : idx) i = Eigen::Index(rng() % std::uint64_t(frames));
            gatherColumns(data, idx, xb);
            auto recon = dec.forward(enc.forward(xb));
            mseLoss<float>(recon, xb, &dOut);
            dec.backward(dOut, gDec, &dCode);
            enc.backward(dCode, gEnc);
            adamEnc.step(ae.encoder, gEnc, threads);
            adamDec.step(ae.decoder, gDec, threads);
        };
        const Timing t = measure(step, seconds, flopsPerFrame({&ae.encoder, &ae.decoder}), batch);
        std::printf("autoencoder frames_per_s %.0f gflops %.1f\n", t.framesPerSecond, t.gflops);
    }
    {   // regression DNN: 51 frames × 30-d input, three tanh layers, linear output
        Mlp net({{1530, 512, 512, 512, 3}, {Activation::Tanh, Activation::Tanh, Activation::Tanh, Activation::Linear}}, 4);
        const Eigen::MatrixXf data = randomData(1530, frames, 5), targets = randomData(3, frames, 6);
        MlpPass<float> pass(net, batch, threads);
        Adam adam(net);
        MlpGradients<float> g = net.zeroGradients();
        Eigen::MatrixXf xb(1530, batch), yb(3, batch), dOut;
        std::vector<Eigen::Index> idx(batch);
        std::mt19937_64 rng(7);
        auto step = [&] {
            for (auto& i : idx) i = Eigen::Index(rng() % std::uint64_t(frames));
            gatherColumns(data, idx, xb);
            gatherColumns(targets, idx, yb);
            mseLoss<float>(pass.forward(xb), yb, &dOut);
            pass.backward(dOut, g);
            adam.step(net, g, threads);
        };
        const Timing t = measure(step, seconds, flopsPerFrame({&net}), batch);
        std::printf("regression frames_per_s %.0f gflops %.1f\n", t.framesPerSecond, t.gflops);
    }
    return 0;
}
