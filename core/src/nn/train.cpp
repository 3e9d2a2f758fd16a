// The mini-batch training loop, regression and autoencoder helpers, layer-wise pre-training.
#include "headmotion/nn.h"
#include "headmotion/seed.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace headmotion::nn {

namespace {

// The streams of a training run under seed.h's rule.
constexpr std::uint64_t kBatchOrderTag = 0xBA7C40;
constexpr std::uint64_t kInputNoiseTag = 0x4015E;
constexpr std::uint64_t kEncoderTag = 0xE4C0DE, kDecoderTag = 0xDEC0DE;

void shuffle(std::vector<Eigen::Index>& v, Rng& rng) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.uniformBelow(i)]);
}

std::string describe(double x) { return std::isnan(x) ? "NaN" : (x > 0 ? "+Inf" : "-Inf"); }

std::string formatRate(double lr) {
    std::ostringstream s;
    s << lr;
    return s.str();
}

}  // namespace

void gatherColumns(const Eigen::MatrixXf& source, const std::vector<Eigen::Index>& batch, Eigen::MatrixXf& dest) {
    if (dest.rows() != source.rows() || dest.cols() < Eigen::Index(batch.size()))
        throw std::invalid_argument("gatherColumns: destination too small");
    for (std::size_t j = 0; j < batch.size(); ++j) dest.col(Eigen::Index(j)) = source.col(batch[j]);
}

TrainResult train(TrainingProblem& problem, const TrainOptions& options) {
    if (problem.nets.empty() || !problem.batchStep) throw std::invalid_argument("train: no nets or no batchStep");
    if (problem.trainFrames <= 0)
        throw TrainingError(options.modelName + ": no training frames");
    if (options.batchSize <= 0 || options.maxEpochs < 0)
        throw std::invalid_argument("train: batch size must be positive and epochs non-negative");
    const int threads = resolveThreads(options.threads);

    std::vector<Adam> adams;
    std::vector<MlpGradients<float>> grads;
    for (Mlp* net : problem.nets) {
        adams.emplace_back(*net, options.adam);
        grads.push_back(net->zeroGradients());
    }
    std::vector<Mlp> best;
    for (Mlp* net : problem.nets) best.push_back(*net);

    Rng rng(options.seed, kBatchOrderTag);
    std::vector<Eigen::Index> order(std::size_t(problem.trainFrames));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    std::vector<Eigen::Index> batch;
    batch.reserve(std::size_t(options.batchSize));
    const std::size_t batchesPerEpoch = (order.size() + options.batchSize - 1) / options.batchSize;

    TrainResult result;
    const bool validating = bool(problem.validationLoss);
    double bestValid = std::numeric_limits<double>::infinity();
    int sinceBest = 0;
    result.bestValidLoss = std::numeric_limits<double>::quiet_NaN();

    for (int epoch = 1; epoch <= options.maxEpochs; ++epoch) {
        const auto start = std::chrono::steady_clock::now();
        shuffle(order, rng);
        double lossSum = 0;
        std::size_t batches = 0;
        for (std::size_t first = 0; first < order.size(); first += std::size_t(options.batchSize)) {
            if (options.cancel && options.cancel->load()) {
                result.cancelled = true;
                break;
            }
            const std::size_t last = std::min(order.size(), first + std::size_t(options.batchSize));
            batch.assign(order.begin() + std::ptrdiff_t(first), order.begin() + std::ptrdiff_t(last));
            const double loss = problem.batchStep(batch, grads);
            if (!std::isfinite(loss))
                throw TrainingError(options.modelName + ": training loss is " + describe(loss) + " at epoch " +
                                    std::to_string(epoch) + ", batch " + std::to_string(batches + 1) + " of " +
                                    std::to_string(batchesPerEpoch) +
                                    "; the inputs may contain NaN/Inf or the learning rate (" +
                                    formatRate(options.adam.learningRate) + ") is too high");
            for (std::size_t i = 0; i < problem.nets.size(); ++i) adams[i].step(*problem.nets[i], grads[i], threads);
            lossSum += loss;
            ++batches;
        }
        if (result.cancelled) break;

        EpochReport report;
        report.modelName = options.modelName;
        report.epoch = epoch;
        report.maxEpochs = options.maxEpochs;
        report.trainLoss = lossSum / double(std::max<std::size_t>(1, batches));
        report.validLoss = std::numeric_limits<double>::quiet_NaN();
        if (validating) {
            report.validLoss = problem.validationLoss();
            if (!std::isfinite(report.validLoss))
                throw TrainingError(options.modelName + ": validation loss is " + describe(report.validLoss) +
                                    " after epoch " + std::to_string(epoch) + " (batch " + std::to_string(batches) +
                                    " of " + std::to_string(batchesPerEpoch) + " was the last)");
            report.improved = report.validLoss < bestValid;
        } else {
            report.improved = true;
        }
        if (report.improved) {
            bestValid = report.validLoss;
            result.bestEpoch = epoch;
            sinceBest = 0;
            if (validating)
                for (std::size_t i = 0; i < problem.nets.size(); ++i) best[i] = *problem.nets[i];
        } else {
            ++sinceBest;
        }
        if (problem.addMetrics) problem.addMetrics(report);
        report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        result.epochs = epoch;
        result.finalTrainLoss = report.trainLoss;
        result.history.push_back(report);
        if (options.onEpoch) options.onEpoch(report);
        if (validating && options.patience > 0 && sinceBest >= options.patience) {
            result.stoppedEarly = true;
            break;
        }
    }
    if (validating && result.bestEpoch > 0) {
        for (std::size_t i = 0; i < problem.nets.size(); ++i) *problem.nets[i] = best[i];
        result.bestValidLoss = bestValid;
    }
    return result;
}

double evaluateMse(const Mlp& net, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf& targets, int threads) {
    if (inputs.cols() != targets.cols() || targets.rows() != net.outputSize())
        throw std::invalid_argument("evaluateMse: inputs and targets do not match the network");
    const Eigen::Index chunk = 4096;
    double sum = 0;
    for (Eigen::Index c = 0; c < inputs.cols(); c += chunk) {
        const Eigen::Index n = std::min(chunk, inputs.cols() - c);
        Eigen::MatrixXf pred = net.predict(inputs.middleCols(c, n), threads);
        sum += mseLoss<float>(pred, targets.middleCols(c, n)) * double(pred.size());
    }
    return inputs.cols() == 0 ? 0.0 : sum / double(targets.size());
}

TrainResult trainRegression(Mlp& net, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf& targets,
                            const Eigen::MatrixXf* validInputs, const Eigen::MatrixXf* validTargets,
                            const TrainOptions& options) {
    if (inputs.rows() != net.inputSize() || targets.rows() != net.outputSize() || inputs.cols() != targets.cols())
        throw std::invalid_argument("trainRegression: inputs " + std::to_string(inputs.rows()) + "×" +
                                    std::to_string(inputs.cols()) + " and targets " + std::to_string(targets.rows()) +
                                    "×" + std::to_string(targets.cols()) + " do not fit a " +
                                    std::to_string(net.inputSize()) + "→" + std::to_string(net.outputSize()) + " net");
    if (bool(validInputs) != bool(validTargets) ||
        (validInputs && (validInputs->rows() != inputs.rows() || validTargets->rows() != targets.rows() ||
                         validInputs->cols() != validTargets->cols())))
        throw std::invalid_argument("trainRegression: validation inputs and targets do not match");
    const int threads = resolveThreads(options.threads);
    const int batchSize = int(std::min<Eigen::Index>(options.batchSize, std::max<Eigen::Index>(1, inputs.cols())));
    MlpPass<float> pass(net, batchSize, threads);
    Eigen::MatrixXf xb(inputs.rows(), batchSize), yb(targets.rows(), batchSize), dOut(targets.rows(), batchSize);

    TrainingProblem problem;
    problem.nets = {&net};
    problem.trainFrames = inputs.cols();
    problem.batchStep = [&](const std::vector<Eigen::Index>& batch, std::vector<MlpGradients<float>>& grads) {
        const Eigen::Index n = Eigen::Index(batch.size());
        gatherColumns(inputs, batch, xb);
        gatherColumns(targets, batch, yb);
        auto out = pass.forward(xb, 0, n);
        const double loss = mseLoss<float>(out, yb.leftCols(n), &dOut);
        pass.backward(dOut, grads[0]);
        return loss;
    };
    if (validInputs && validInputs->cols() > 0)
        problem.validationLoss = [&] { return evaluateMse(net, *validInputs, *validTargets, threads); };
    return train(problem, options);
}

Autoencoder makeAutoencoder(const std::vector<int>& encoderSizes, Activation hidden, Activation code,
                            Activation output, std::uint64_t seed) {
    if (encoderSizes.size() < 2) throw std::invalid_argument("makeAutoencoder: need at least input and code sizes");
    MlpSpec enc{encoderSizes, std::vector<Activation>(encoderSizes.size() - 1, hidden)};
    enc.activations.back() = code;
    MlpSpec dec{std::vector<int>(encoderSizes.rbegin(), encoderSizes.rend()),
                std::vector<Activation>(encoderSizes.size() - 1, hidden)};
    dec.activations.back() = output;
    const std::uint64_t encSeed = seedFor(seed, kEncoderTag), decSeed = seedFor(seed, kDecoderTag);
    return {Mlp(enc, encSeed), Mlp(dec, decSeed)};
}

TrainResult trainAutoencoder(Autoencoder& ae, const Eigen::MatrixXf& inputs, const Eigen::MatrixXf* validInputs,
                             const TrainOptions& options, double inputNoise) {
    if (inputs.rows() != ae.encoder.inputSize() || ae.decoder.outputSize() != ae.encoder.inputSize() ||
        ae.decoder.inputSize() != ae.encoder.outputSize())
        throw std::invalid_argument("trainAutoencoder: encoder/decoder sizes do not fit the " +
                                    std::to_string(inputs.rows()) + "-d input");
    if (validInputs && validInputs->rows() != inputs.rows())
        throw std::invalid_argument("trainAutoencoder: validation input has the wrong dimension");
    const int threads = resolveThreads(options.threads);
    const int batchSize = int(std::min<Eigen::Index>(options.batchSize, std::max<Eigen::Index>(1, inputs.cols())));
    MlpPass<float> enc(ae.encoder, batchSize, threads), dec(ae.decoder, batchSize, threads);
    Eigen::MatrixXf xb(inputs.rows(), batchSize), xNoisy(inputs.rows(), batchSize), dOut, dCode;
    Rng noiseRng(options.seed, kInputNoiseTag);

    TrainingProblem problem;
    problem.nets = {&ae.encoder, &ae.decoder};
    problem.trainFrames = inputs.cols();
    problem.batchStep = [&](const std::vector<Eigen::Index>& batch, std::vector<MlpGradients<float>>& grads) {
        const Eigen::Index n = Eigen::Index(batch.size());
        gatherColumns(inputs, batch, xb);
        const Eigen::MatrixXf* in = &xb;
        if (inputNoise > 0) {
            for (Eigen::Index j = 0; j < n; ++j)
                for (Eigen::Index r = 0; r < xb.rows(); ++r)
                    xNoisy(r, j) = xb(r, j) + float(inputNoise * noiseRng.normal());
            in = &xNoisy;
        }
        auto code = enc.forward(*in, 0, n);
        auto recon = dec.forward(code);
        const double loss = mseLoss<float>(recon, xb.leftCols(n), &dOut);
        dec.backward(dOut, grads[1], &dCode);
        enc.backward(dCode, grads[0]);
        return loss;
    };
    if (validInputs && validInputs->cols() > 0)
        problem.validationLoss = [&] {
            Eigen::MatrixXf recon = ae.reconstruct(*validInputs, threads);
            return mseLoss<float>(recon, *validInputs);
        };
    return train(problem, options);
}

std::vector<TrainResult> pretrainAutoencoder(Autoencoder& ae, const Eigen::MatrixXf& inputs,
                                             const Eigen::MatrixXf* validInputs, const TrainOptions& options,
                                             double inputNoise) {
    const std::size_t depth = ae.encoder.layers.size();
    if (ae.decoder.layers.size() != depth)
        throw std::invalid_argument("pretrainAutoencoder: encoder and decoder depths differ");
    const int threads = resolveThreads(options.threads);
    std::vector<TrainResult> results;
    Eigen::MatrixXf codes, validCodes;
    const Eigen::MatrixXf* current = &inputs;
    const Eigen::MatrixXf* currentValid = validInputs;
    for (std::size_t i = 0; i < depth; ++i) {
        Autoencoder shallow;
        shallow.encoder.layers = {ae.encoder.layers[i]};
        shallow.decoder.layers = {ae.decoder.layers[depth - 1 - i]};
        TrainOptions level = options;
        level.modelName = options.modelName + "/layer" + std::to_string(i);
        level.seed = options.seed + i;
        results.push_back(trainAutoencoder(shallow, *current, currentValid, level, inputNoise));
        ae.encoder.layers[i] = shallow.encoder.layers[0];
        ae.decoder.layers[depth - 1 - i] = shallow.decoder.layers[0];
        if (results.back().cancelled) break;
        if (i + 1 < depth) {
            Eigen::MatrixXf next = shallow.encoder.predict(*current, threads);
            codes.swap(next);
            current = &codes;
            if (currentValid) {
                Eigen::MatrixXf nextValid = shallow.encoder.predict(*currentValid, threads);
                validCodes.swap(nextValid);
                currentValid = &validCodes;
            }
        }
    }
    return results;
}

}  // namespace headmotion::nn
