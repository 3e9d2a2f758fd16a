// The CCCAE / AE embedder, the context regression DNN and the post-filter DAE (models.h).
#include "headmotion/systems.h"
#include "headmotion/models.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "headmotion/cca.h"
#include "headmotion/cca_context.h"
#include "headmotion/error.h"
#include "headmotion/seed.h"
#include "headmotion/table.h"

namespace headmotion {

namespace {

// The streams a model's training draws from, under seed.h's rule (Rng(seed, tag), seedFor).
constexpr uint64_t kPretrainTag = 0x93E7;        // layer-wise pre-training (before fine-tuning)
constexpr uint64_t kPretrainPickTag = 0x91C4;    // the regressor's pre-training subset
constexpr uint64_t kMirrorTag = 0x3199;          // the decoder mirrored for that pre-training
constexpr uint64_t kDropoutTag = 0xD909;         // input dropout
constexpr uint64_t kFineTuneTag = 0xF17E;        // the post-filter's training after pre-training

nn::TrainOptions trainOptions(const TrainingConfig& t, const std::string& name, uint64_t seed, const TrainHooks& hooks) {
    nn::TrainOptions o;
    o.modelName = name;
    o.maxEpochs = t.epochs;
    o.batchSize = t.batch;
    o.patience = t.patience;
    o.seed = seed;
    o.threads = hooks.threads;
    o.adam.learningRate = t.learningRate;
    o.cancel = hooks.cancel;
    o.onEpoch = hooks.onEpoch;
    return o;
}

// The masked frames of all sequences, side by side (order kept: consecutive frames stay
// consecutive), for the per-frame models.
void gatherMasked(const std::vector<SequenceView>& seqs, Eigen::MatrixXf* features, Eigen::MatrixXf* motion) {
    Eigen::Index total = 0, dims = -1;
    for (const auto& s : seqs) {
        for (uint8_t m : *s.mask) total += m ? 1 : 0;
        if (dims < 0) dims = s.features->rows();
    }
    if (features) features->resize(std::max<Eigen::Index>(dims, 0), total);
    if (motion) motion->resize(3, total);
    Eigen::Index j = 0;
    for (const auto& s : seqs)
        for (Eigen::Index t = 0; t < s.features->cols(); ++t) {
            if (!(*s.mask)[std::size_t(t)]) continue;
            if (features) features->col(j) = s.features->col(t);
            if (motion) motion->col(j) = s.motion->col(t);
            ++j;
        }
}

Normaliser fitMasked(const std::vector<SequenceView>& seqs, bool motion) {
    Eigen::MatrixXf x;
    if (motion)
        gatherMasked(seqs, nullptr, &x);
    else
        gatherMasked(seqs, &x, nullptr);
    if (x.cols() == 0) throw std::invalid_argument("no speaking frames in the training split");
    return Normaliser::fit(x, {});
}

Eigen::MatrixXf denormalise(const Normaliser& n, const Eigen::MatrixXf& x) {
    return (x.array().colwise() / n.scale.array()).colwise() + n.mean.array();
}

std::string number(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

}  // namespace

// ---- (A) ----------------------------------------------------------------------------------------

Eigen::MatrixXf WaveformEmbedder::normalise(const Eigen::MatrixXf& waveform) const {
    return input.apply(headmotion::muLaw(waveform, muLaw));
}

Eigen::MatrixXf WaveformEmbedder::embed(const Eigen::MatrixXf& waveform, int threads) const {
    return net.encode(normalise(waveform), threads);
}

WaveformEmbedder makeEmbedder(const CccaeConfig& config, const std::string& name, double alpha, uint64_t seed) {
    std::vector<int> sizes{kFrameLength};
    for (int h : config.encoderHidden) sizes.push_back(h);
    sizes.push_back(config.bottleneck);
    WaveformEmbedder m;
    m.name = name;
    m.alpha = alpha;
    m.muLaw = config.muLaw;
    m.net = nn::makeAutoencoder(sizes, config.hiddenActivation, config.codeActivation, config.outputActivation, seed);
    return m;
}

std::vector<nn::TrainResult> pretrainEmbedder(WaveformEmbedder& model, const std::vector<SequenceView>& train,
                                              const std::vector<SequenceView>& valid, const CccaeConfig& config,
                                              uint64_t seed, const TrainHooks& hooks) {
    Eigen::MatrixXf x, xv;
    gatherMasked(train, &x, nullptr);
    if (x.cols() == 0) throw std::invalid_argument("no speaking frames in the training split");
    model.input = Normaliser::fit(muLaw(x, model.muLaw), {});
    model.motion = fitMasked(train, true);
    if (config.train.pretrainEpochs <= 0) return {};
    gatherMasked(valid, &xv, nullptr);
    x = model.normalise(x);
    if (xv.cols()) xv = model.normalise(xv);
    TrainingConfig t = config.train;
    t.epochs = t.pretrainEpochs;
    return nn::pretrainAutoencoder(model.net, x, xv.cols() ? &xv : nullptr,
                                   trainOptions(t, "pretrain " + model.name, seedFor(seed, kPretrainTag), hooks));
}

namespace {

// Frames per span of a CCA-context batch (config.h: a batch of 1024 speaking frames is about 8
// spans at random places, and the ±K margins each span needs cost 2K/128 more encoding).
constexpr Eigen::Index kContextSpan = 128;

// Every frame of each sequence, normalised, and the spans of kContextSpan frames holding at least
// one masked frame.
struct ContextData {
    struct Span {
        std::size_t seq;
        Eigen::Index first, count;
    };
    std::vector<Eigen::MatrixXf> x, y;
    std::vector<const FrameMask*> mask;
    std::vector<Span> spans;
    long maskedFrames = 0;
};

ContextData contextData(const WaveformEmbedder& model, const std::vector<SequenceView>& seqs) {
    ContextData d;
    for (const SequenceView& s : seqs) {
        const std::size_t q = d.x.size();
        d.x.push_back(model.normalise(*s.features));
        d.y.push_back(model.motion.apply(*s.motion));
        d.mask.push_back(s.mask);
        const Eigen::Index n = s.features->cols();
        for (Eigen::Index a = 0; a < n; a += kContextSpan) {
            const Eigen::Index count = std::min(kContextSpan, n - a);
            long masked = 0;
            for (Eigen::Index t = a; t < a + count; ++t) masked += (*s.mask)[std::size_t(t)] ? 1 : 0;
            if (masked) d.spans.push_back({q, a, count});
            d.maskedFrames += masked;
        }
    }
    return d;
}

// The CCA term's mean over an epoch's batches and the last validation scores: the metrics both
// fine-tunings add to each epoch's report.
struct FineTuneMetrics {
    double ccaSum = 0;
    long ccaCount = 0;
    double validRecon = std::numeric_limits<double>::quiet_NaN(), validCca = validRecon;

    void addCca(double c) {
        ccaSum += c;
        ++ccaCount;
    }
    // Reports the epoch's mean CCA (and the validation scores when validating), then starts
    // the next epoch's mean.
    void report(nn::EpochReport& r, bool validating) {
        r.metrics.push_back({"cca", ccaCount ? ccaSum / double(ccaCount) : std::numeric_limits<double>::quiet_NaN()});
        if (validating) {
            r.metrics.push_back({"valid_recon", validRecon});
            r.metrics.push_back({"valid_cca", validCca});
        }
        ccaSum = 0;
        ccaCount = 0;
    }
};

DeepCcaOptions ccaOptions(const CccaeConfig& config) {
    DeepCcaOptions cca;
    cca.components = config.ccaComponents;
    cca.r1 = cca.r2 = config.ccaReg;
    return cca;
}

// Fine-tuning of a CCCAE whose CCA term sees ±K frames of bottleneck (cca_context.h): each batch
// encodes whole spans with their ±K margins, reconstructs the masked centre frames, and filters
// their bottleneck over the context for the CCA with the motion.
class ContextFineTune {
public:
    ContextFineTune(WaveformEmbedder& model, const ContextData& tr, const ContextData& va, const CccaeConfig& config,
                    int threads, int spansPerBatch)
        : model_(model),
          tr_(tr),
          va_(va),
          config_(config),
          k_(config.ccaContext),
          dims_(config.bottleneck),
          threads_(threads),
          maxEncoded_(spansPerBatch * int(kContextSpan + 2 * k_)),
          maxDecoded_(spansPerBatch * int(kContextSpan)),
          enc_(model.net.encoder, maxEncoded_, threads),
          dec_(model.net.decoder, maxDecoded_, threads),
          xb_(kFrameLength, maxEncoded_),
          xSel_(kFrameLength, maxDecoded_),
          codeSel_(dims_, maxDecoded_),
          h_(dims_, maxDecoded_),
          ySel_(3, maxDecoded_),
          dCode_(dims_, maxEncoded_),
          cca_(ccaOptions(config)),
          alpha_(model.alpha),
          minCcaBatch_(std::max<Eigen::Index>(2 * config.bottleneck, config.train.batch / 2)) {}

    nn::TrainResult run(uint64_t seed, const TrainHooks& hooks, int spansPerBatch, double* validRecon, double* validCca) {
        nn::TrainingProblem problem;
        problem.nets = {&model_.net.encoder, &model_.net.decoder, &model_.ccaFilter};
        problem.trainFrames = Eigen::Index(tr_.spans.size());
        problem.batchStep = [this](const std::vector<Eigen::Index>& b, std::vector<nn::MlpGradients<float>>& grads) {
            return batchStep(b, grads);
        };
        const bool validating = va_.maskedFrames > 2 * config_.bottleneck;
        if (validating)
            problem.validationLoss = [this] {
                evaluateValid();
                return metrics_.validRecon - alpha_ * metrics_.validCca;
            };
        problem.addMetrics = [this, validating](nn::EpochReport& r) { metrics_.report(r, validating); };
        nn::TrainOptions opt = trainOptions(config_.train, model_.name, seed, hooks);
        opt.batchSize = spansPerBatch;
        const nn::TrainResult result = nn::train(problem, opt);
        if (validating) {
            evaluateValid();
            *validRecon = metrics_.validRecon;
            *validCca = metrics_.validCca;
        }
        return result;
    }

private:
    struct Placed {
        Eigen::Index lo, len, offset;          // encoded frames [lo, lo + len) of the sequence at `offset` in xb
        std::vector<Eigen::Index> centre;      // masked frames, relative to lo
        Eigen::Index firstSelected;            // their first column in the selections
    };

    double batchStep(const std::vector<Eigen::Index>& b, std::vector<nn::MlpGradients<float>>& grads) {
        Eigen::Index total = 0;
        const Eigen::Index m = place(b, total);
        const Eigen::MatrixXf code = enc_.forward(xb_, 0, total);
        for (const Placed& p : placed_)
            for (std::size_t j = 0; j < p.centre.size(); ++j)
                codeSel_.col(p.firstSelected + Eigen::Index(j)) = code.col(p.offset + p.centre[j]);
        auto recon = dec_.forward(codeSel_, 0, m);
        const double loss = nn::mseLoss<float>(recon, xSel_.leftCols(m), &dOut_);
        dec_.backward(dOut_, grads[1], &dCodeSel_);
        dCode_.leftCols(total).setZero();
        for (const Placed& p : placed_)
            for (std::size_t j = 0; j < p.centre.size(); ++j)
                dCode_.col(p.offset + p.centre[j]) += dCodeSel_.col(p.firstSelected + Eigen::Index(j));
        grads[2].weight[0].setZero();
        grads[2].bias[0].setZero();
        const double c = m >= minCcaBatch_ ? ccaStep(code, m, grads[2]) : 0;
        enc_.backward(dCode_.leftCols(total), grads[0]);
        return loss - alpha_ * c;
    }

    // Lays the batch's spans with their margins side by side in xb (`total` columns) and selects
    // their masked frames into xSel and ySel; returns how many were selected.
    Eigen::Index place(const std::vector<Eigen::Index>& b, Eigen::Index& total) {
        placed_.clear();
        Eigen::Index m = 0;
        for (Eigen::Index i : b) {
            const ContextData::Span& s = tr_.spans[std::size_t(i)];
            const Eigen::MatrixXf& x = tr_.x[s.seq];
            Placed p;
            p.lo = std::max<Eigen::Index>(0, s.first - k_);
            p.len = std::min<Eigen::Index>(x.cols(), s.first + s.count + k_) - p.lo;
            p.offset = total;
            p.firstSelected = m;
            xb_.middleCols(total, p.len) = x.middleCols(p.lo, p.len);
            for (Eigen::Index t = s.first; t < s.first + s.count; ++t)
                if ((*tr_.mask[s.seq])[std::size_t(t)]) {
                    p.centre.push_back(t - p.lo);
                    xSel_.col(m) = x.col(t);
                    ySel_.col(m) = tr_.y[s.seq].col(t);
                    ++m;
                }
            total += p.len;
            placed_.push_back(std::move(p));
        }
        return m;
    }

    // The CCA of the m selected frames' filtered bottleneck with their motion; with alpha > 0 its
    // gradient goes into dCode and the filter's gradients.
    double ccaStep(const Eigen::MatrixXf& code, Eigen::Index m, nn::MlpGradients<float>& filterGrads) {
        // h for the masked centre frames, span by span (a span's margins are its neighbours;
        // at a sequence's ends the edge frames repeat, as in embed()).
        std::vector<Eigen::MatrixXf> spanCode;
        for (const Placed& p : placed_) {
            spanCode.push_back(code.middleCols(p.offset, p.len));
            for (std::size_t j = 0; j < p.centre.size(); ++j)
                h_.col(p.firstSelected + Eigen::Index(j)) =
                    applyContextFilter(model_.ccaFilter.layers[0], spanCode.back(), p.centre[j], 1);
        }
        const double c = deepCca(Eigen::Ref<const Eigen::MatrixXf>(h_.leftCols(m)),
                                 Eigen::Ref<const Eigen::MatrixXf>(ySel_.leftCols(m)), cca_, alpha_ > 0 ? &dH_ : nullptr);
        if (alpha_ > 0) {
            dH_ *= -float(alpha_);
            for (std::size_t q = 0; q < placed_.size(); ++q) {
                const Placed& p = placed_[q];
                Eigen::MatrixXf dSpan = Eigen::MatrixXf::Zero(dims_, p.len);
                for (std::size_t j = 0; j < p.centre.size(); ++j)
                    contextFilterBackward(model_.ccaFilter.layers[0], spanCode[q], p.centre[j], 1,
                                          Eigen::MatrixXf(dH_.col(p.firstSelected + Eigen::Index(j))), dSpan, filterGrads);
                dCode_.middleCols(p.offset, p.len) += dSpan;
            }
        }
        metrics_.addCca(c);
        return c;
    }

    // Reconstruction MSE and CCA on the validation split's masked frames, into metrics_.
    void evaluateValid() {
        long n = 0;
        for (const FrameMask* mk : va_.mask)
            for (uint8_t v : *mk) n += v ? 1 : 0;
        Eigen::MatrixXf xs(kFrameLength, n), cs(dims_, n), hs(dims_, n), ys(3, n);
        Eigen::Index j = 0;
        for (std::size_t q = 0; q < va_.x.size(); ++q) {
            const Eigen::MatrixXf code = model_.net.encoder.predict(va_.x[q], threads_);
            const Eigen::MatrixXf hq = applyContextFilter(model_.ccaFilter.layers[0], code, 0, code.cols());
            for (Eigen::Index t = 0; t < code.cols(); ++t)
                if ((*va_.mask[q])[std::size_t(t)]) {
                    xs.col(j) = va_.x[q].col(t), cs.col(j) = code.col(t), hs.col(j) = hq.col(t), ys.col(j) = va_.y[q].col(t);
                    ++j;
                }
        }
        metrics_.validRecon = nn::mseLoss<float>(model_.net.decoder.predict(cs, threads_), xs);
        metrics_.validCca = n >= 2 ? deepCca(Eigen::Ref<const Eigen::MatrixXf>(hs), Eigen::Ref<const Eigen::MatrixXf>(ys), cca_)
                                   : std::numeric_limits<double>::quiet_NaN();
    }

    WaveformEmbedder& model_;
    const ContextData& tr_;
    const ContextData& va_;
    const CccaeConfig& config_;
    const int k_;
    const Eigen::Index dims_;
    const int threads_;
    const int maxEncoded_, maxDecoded_;
    nn::MlpPass<float> enc_, dec_;
    Eigen::MatrixXf xb_, xSel_, codeSel_, h_, ySel_, dCode_, dOut_, dCodeSel_, dH_;
    const DeepCcaOptions cca_;
    const double alpha_;
    const Eigen::Index minCcaBatch_;
    std::vector<Placed> placed_;
    FineTuneMetrics metrics_;
};

nn::TrainResult fineTuneWithContext(WaveformEmbedder& model, const std::vector<SequenceView>& train,
                                    const std::vector<SequenceView>& valid, const CccaeConfig& config, uint64_t seed,
                                    const TrainHooks& hooks, double* validRecon, double* validCca) {
    model.ccaFilter = makeContextFilter(config.bottleneck, config.ccaContext);
    const ContextData tr = contextData(model, train), va = contextData(model, valid);
    if (tr.spans.empty()) throw std::invalid_argument("no speaking frames in the training split");
    const int threads = nn::resolveThreads(hooks.threads);
    const double meanMasked = double(tr.maskedFrames) / double(tr.spans.size());
    const int spansPerBatch = std::max(1, int(std::lround(double(config.train.batch) / meanMasked)));
    ContextFineTune fineTune(model, tr, va, config, threads, spansPerBatch);
    return fineTune.run(seed, hooks, spansPerBatch, validRecon, validCca);
}

// Frame-wise fine-tuning of the AE or CCCAE: reconstruction MSE minus alpha times the CCA of
// each batch's bottleneck with its motion (batches of random frames, or consecutive blocks).
void fineTuneFrames(WaveformEmbedder& model, const std::vector<SequenceView>& train, const std::vector<SequenceView>& valid,
                    const CccaeConfig& config, uint64_t seed, const TrainHooks& hooks, EmbedderTraining& result) {
    Eigen::MatrixXf x, y, xv, yv;
    gatherMasked(train, &x, &y);
    gatherMasked(valid, &xv, &yv);
    x = model.normalise(x);
    y = model.motion.apply(y);
    if (xv.cols()) {
        xv = model.normalise(xv);
        yv = model.motion.apply(yv);
    }

    const int threads = nn::resolveThreads(hooks.threads);
    const Eigen::Index frames = x.cols();
    const int batch = int(std::min<Eigen::Index>(config.train.batch, std::max<Eigen::Index>(1, frames)));
    const bool consecutive = config.ccaBatching == "consecutive";
    // Consecutive batching: each "frame" the loop shuffles is a block of `batch` consecutive
    // training frames (the last block takes the remainder), one block per step.
    const Eigen::Index blocks = std::max<Eigen::Index>(1, frames / batch);
    const int maxBatch = consecutive ? int(frames - (blocks - 1) * batch) : batch;
    nn::MlpPass<float> enc(model.net.encoder, maxBatch, threads), dec(model.net.decoder, maxBatch, threads);
    Eigen::MatrixXf xb(x.rows(), maxBatch), yb(3, maxBatch), dOut, dCode, dCca;
    const DeepCcaOptions cca = ccaOptions(config);
    const double alpha = model.alpha;
    const Eigen::Index minCcaBatch = std::max<Eigen::Index>(2 * config.bottleneck, batch / 2);
    FineTuneMetrics metrics;

    nn::TrainingProblem problem;
    problem.nets = {&model.net.encoder, &model.net.decoder};
    problem.trainFrames = consecutive ? blocks : frames;
    std::vector<Eigen::Index> cols;
    problem.batchStep = [&](const std::vector<Eigen::Index>& b, std::vector<nn::MlpGradients<float>>& grads) {
        const std::vector<Eigen::Index>* use = &b;
        if (consecutive) {
            const Eigen::Index first = b[0] * batch, last = b[0] == blocks - 1 ? frames : first + batch;
            cols.resize(std::size_t(last - first));
            for (Eigen::Index i = first; i < last; ++i) cols[std::size_t(i - first)] = i;
            use = &cols;
        }
        const Eigen::Index n = Eigen::Index(use->size());
        nn::gatherColumns(x, *use, xb);
        nn::gatherColumns(y, *use, yb);
        auto code = enc.forward(xb, 0, n);
        auto recon = dec.forward(code);
        const double loss = nn::mseLoss<float>(recon, xb.leftCols(n), &dOut);
        dec.backward(dOut, grads[1], &dCode);
        double c = 0;
        if (n >= minCcaBatch) {
            // The CCA value is always computed (it is reported for the AE too); its gradient only
            // enters the objective with alpha > 0.
            c = deepCca(Eigen::Ref<const Eigen::MatrixXf>(code), Eigen::Ref<const Eigen::MatrixXf>(yb.leftCols(n)), cca,
                        alpha > 0 ? &dCca : nullptr);
            if (alpha > 0) dCode -= float(alpha) * dCca;
            metrics.addCca(c);
        }
        enc.backward(dCode, grads[0]);
        return loss - alpha * c;
    };
    auto evaluateValid = [&] {
        const Eigen::MatrixXf code = model.net.encoder.predict(xv, threads);
        const Eigen::MatrixXf recon = model.net.decoder.predict(code, threads);
        metrics.validRecon = nn::mseLoss<float>(recon, xv);
        metrics.validCca = xv.cols() >= 2 ? deepCca(Eigen::Ref<const Eigen::MatrixXf>(code), Eigen::Ref<const Eigen::MatrixXf>(yv), cca)
                                          : std::numeric_limits<double>::quiet_NaN();
    };
    const bool validating = xv.cols() > 2 * config.bottleneck;
    if (validating)
        problem.validationLoss = [&] {
            evaluateValid();
            return metrics.validRecon - alpha * metrics.validCca;
        };
    problem.addMetrics = [&](nn::EpochReport& r) { metrics.report(r, validating); };
    nn::TrainOptions opt = trainOptions(config.train, model.name, seed, hooks);
    if (consecutive) opt.batchSize = 1;
    result.fineTuning = nn::train(problem, opt);
    if (validating) {
        evaluateValid();
        result.validReconstruction = metrics.validRecon;
        result.validCca = metrics.validCca;
    }
}

}  // namespace

EmbedderTraining trainEmbedder(WaveformEmbedder& model, const std::vector<SequenceView>& train,
                               const std::vector<SequenceView>& valid, const CccaeConfig& config, uint64_t seed,
                               const TrainHooks& hooks, const WaveformEmbedder* pretrained) {
    if (config.ccaContext < 0) throw std::invalid_argument("cccae.cca_context \"auto\" must be resolved before training");
    EmbedderTraining result;
    if (pretrained) {
        const std::string name = model.name;
        const double alpha = model.alpha;
        model = *pretrained;
        model.name = name;
        model.alpha = alpha;
    } else {
        result.pretraining = pretrainEmbedder(model, train, valid, config, seed, hooks);
        for (const auto& r : result.pretraining)
            if (r.cancelled) {
                result.fineTuning.cancelled = true;
                return result;
            }
    }
    model.ccaFilter = nn::Mlp{};
    if (model.alpha > 0 && config.ccaContext > 0)
        result.fineTuning = fineTuneWithContext(model, train, valid, config, seed, hooks, &result.validReconstruction, &result.validCca);
    else
        fineTuneFrames(model, train, valid, config, seed, hooks, result);
    return result;
}

// ---- (B) ----------------------------------------------------------------------------------------

Eigen::MatrixXf contextWindows(const Eigen::MatrixXf& normalised, const std::vector<Eigen::Index>& frames, int context) {
    const Eigen::Index d = normalised.rows(), n = normalised.cols();
    const int span = 2 * context + 1;
    Eigen::MatrixXf out(d * span, Eigen::Index(frames.size()));
    for (std::size_t j = 0; j < frames.size(); ++j) {
        const Eigen::Index t = frames[j];
        for (int o = 0; o < span; ++o) {
            const Eigen::Index f = std::clamp<Eigen::Index>(t + o - context, 0, n - 1);
            out.block(Eigen::Index(o) * d, Eigen::Index(j), d, 1) = normalised.col(f);
        }
    }
    return out;
}

Eigen::MatrixXf ContextRegressor::predict(const Eigen::MatrixXf& features, int threads) const {
    const Eigen::MatrixXf x = input.apply(features);
    Eigen::MatrixXf out(3, x.cols());
    const Eigen::Index chunk = 2048;
    std::vector<Eigen::Index> frames;
    for (Eigen::Index c = 0; c < x.cols(); c += chunk) {
        const Eigen::Index m = std::min(chunk, x.cols() - c);
        frames.resize(std::size_t(m));
        for (Eigen::Index i = 0; i < m; ++i) frames[std::size_t(i)] = c + i;
        out.middleCols(c, m) = net.predict(contextWindows(x, frames, context), threads);
    }
    return denormalise(target, out);
}

ContextRegressor makeRegressor(const RegressionConfig& config, const std::string& feature, int featureDim, uint64_t seed) {
    nn::MlpSpec spec;
    spec.sizes.push_back((2 * config.context + 1) * featureDim);
    for (int h : config.hidden) {
        spec.sizes.push_back(h);
        spec.activations.push_back(config.hiddenActivation);
    }
    spec.sizes.push_back(3);
    spec.activations.push_back(config.outputActivation);
    ContextRegressor m;
    m.feature = feature;
    m.context = config.context;
    m.net = nn::Mlp(spec, seed);
    return m;
}

namespace {

// Normalised copies of every sequence and the (sequence, frame) list of masked frames, with
// the context windows around those frames gathered on demand.
struct RegressionData {
    std::vector<Eigen::MatrixXf> x, y;
    std::vector<std::pair<int, Eigen::Index>> frames;
    int context = 0;
    Eigen::Index dims = 0;  // feature dimensions

    Eigen::Index windowSize() const { return dims * (2 * context + 1); }

    // The context windows of the listed masked frames into xb's columns (their targets into yb).
    void gather(const std::vector<Eigen::Index>& which, Eigen::MatrixXf& xb, Eigen::MatrixXf* yb) const {
        const int span = 2 * context + 1;
        for (std::size_t j = 0; j < which.size(); ++j) {
            const auto [s, t] = frames[std::size_t(which[j])];
            const Eigen::MatrixXf& xs = x[std::size_t(s)];
            const Eigen::Index n = xs.cols();
            for (int o = 0; o < span; ++o) {
                const Eigen::Index f = std::clamp<Eigen::Index>(t + o - context, 0, n - 1);
                xb.block(Eigen::Index(o) * dims, Eigen::Index(j), dims, 1) = xs.col(f);
            }
            if (yb) yb->col(Eigen::Index(j)) = y[std::size_t(s)].col(t);
        }
    }
};

RegressionData regressionData(const ContextRegressor& model, const std::vector<SequenceView>& seqs) {
    RegressionData p;
    p.context = model.context;
    p.dims = model.input.mean.size();
    for (std::size_t s = 0; s < seqs.size(); ++s) {
        p.x.push_back(model.input.apply(*seqs[s].features));
        p.y.push_back(model.target.apply(*seqs[s].motion));
        for (Eigen::Index t = 0; t < seqs[s].features->cols(); ++t)
            if ((*seqs[s].mask)[std::size_t(t)]) p.frames.push_back({int(s), t});
    }
    return p;
}

// Greedy layer-wise pre-training of the hidden layers, as autoencoders (mirrored decoder) on a
// random subset of up to config.pretrainFrames training inputs.
std::vector<nn::TrainResult> pretrainHiddenLayers(ContextRegressor& model, const RegressionData& tr,
                                                  const RegressionConfig& config, uint64_t seed, const TrainHooks& hooks,
                                                  const std::string& modelName) {
    const std::size_t hidden = model.net.layers.size() - 1;
    Rng rng(seed, kPretrainPickTag);
    std::vector<Eigen::Index> pick(tr.frames.size());
    for (std::size_t i = 0; i < pick.size(); ++i) pick[i] = Eigen::Index(i);
    for (std::size_t i = pick.size(); i > 1; --i) std::swap(pick[i - 1], pick[rng.uniformBelow(i)]);
    pick.resize(std::min<std::size_t>(pick.size(), std::size_t(config.pretrainFrames)));
    std::sort(pick.begin(), pick.end());
    Eigen::MatrixXf xp(tr.windowSize(), Eigen::Index(pick.size()));
    tr.gather(pick, xp, nullptr);
    nn::Autoencoder ae;
    for (std::size_t i = 0; i < hidden; ++i) ae.encoder.layers.push_back(model.net.layers[i]);
    std::vector<int> sizes{model.net.inputSize()};
    for (std::size_t i = 0; i < hidden; ++i) sizes.push_back(model.net.layers[i].outputSize());
    const nn::Autoencoder mirror =
        nn::makeAutoencoder(sizes, config.hiddenActivation, config.hiddenActivation, nn::Activation::Linear, seedFor(seed, kMirrorTag));
    ae.decoder = mirror.decoder;
    TrainingConfig t = config.train;
    t.epochs = t.pretrainEpochs;
    std::vector<nn::TrainResult> results =
        nn::pretrainAutoencoder(ae, xp, nullptr, trainOptions(t, "pretrain " + modelName, seedFor(seed, kPretrainTag), hooks));
    for (std::size_t i = 0; i < hidden; ++i) model.net.layers[i] = ae.encoder.layers[i];
    return results;
}

// Inverted dropout on the first n columns of the inputs: each value kept with probability
// 1 - p and scaled by 1/(1 - p), so prediction needs no rescaling.
void dropInputs(Eigen::MatrixXf& xb, Eigen::Index n, double p, Rng& rng) {
    const uint64_t keepBelow = uint64_t((1.0 - p) * 0x1.0p32);
    const float scale = float(1.0 / (1.0 - p));
    float* v = xb.data();
    for (Eigen::Index i = 0; i < xb.rows() * n; ++i) v[i] = (rng.next() >> 32) < keepBelow ? v[i] * scale : 0.0f;
}

// The validation split side by side, for the local-CCA criterion.
struct SideBySide {
    Eigen::MatrixXd truth;
    FrameMask mask;
};

SideBySide sideBySide(const std::vector<SequenceView>& valid) {
    SideBySide v;
    Eigen::Index n = 0;
    for (const auto& s : valid) n += s.features->cols();
    v.truth.resize(3, n);
    n = 0;
    for (const auto& s : valid) {
        v.truth.middleCols(n, s.features->cols()) = s.motion->cast<double>();
        v.mask.insert(v.mask.end(), s.mask->begin(), s.mask->end());
        n += s.features->cols();
    }
    return v;
}

// Mean local CCA of the model's prediction on the validation split side by side.
double validationLocalCca(const ContextRegressor& model, const std::vector<SequenceView>& valid, const SideBySide& truth,
                          const MetricOptions& metric, int threads) {
    Eigen::MatrixXd pred(3, truth.truth.cols());
    Eigen::Index j = 0;
    for (const auto& v : valid) {
        pred.middleCols(j, v.features->cols()) = model.predict(*v.features, threads).cast<double>();
        j += v.features->cols();
    }
    // Always the per-window fit: the models must not depend on how they are later scored, so
    // one run's predictions serve every local-CCA definition (docs/pipeline.md).
    MetricOptions stop = metric;
    stop.fit = LocalCcaFit::kWindow;
    return localCcaSummary(pred, truth.truth, truth.mask, stop).mean;
}

// MSE of the (normalised) prediction on the validation split's masked frames, in chunks.
double validationMse(const nn::Mlp& net, const RegressionData& va, int threads) {
    const Eigen::Index chunk = 2048;
    Eigen::MatrixXf xc(va.windowSize(), chunk), yc(3, chunk);
    std::vector<Eigen::Index> which;
    double sum = 0;
    for (std::size_t c = 0; c < va.frames.size(); c += std::size_t(chunk)) {
        const std::size_t m = std::min<std::size_t>(std::size_t(chunk), va.frames.size() - c);
        which.resize(m);
        for (std::size_t i = 0; i < m; ++i) which[i] = Eigen::Index(c + i);
        va.gather(which, xc, &yc);
        const Eigen::MatrixXf pred = net.predict(xc.leftCols(Eigen::Index(m)), threads);
        sum += (pred - yc.leftCols(Eigen::Index(m))).cast<double>().squaredNorm();
    }
    return sum / double(3 * va.frames.size());
}

}  // namespace

RegressorTraining trainRegressor(ContextRegressor& model, const std::vector<SequenceView>& train,
                                 const std::vector<SequenceView>& valid, const RegressionConfig& config, uint64_t seed,
                                 const TrainHooks& hooks, const std::string& modelName, const MetricOptions& metric) {
    RegressorTraining result;
    model.input = fitMasked(train, false);
    model.target = fitMasked(train, true);
    const int threads = nn::resolveThreads(hooks.threads);
    const RegressionData tr = regressionData(model, train), va = regressionData(model, valid);

    if (config.train.pretrainEpochs > 0 && model.net.layers.size() > 1 && !tr.frames.empty()) {
        result.pretraining = pretrainHiddenLayers(model, tr, config, seed, hooks, modelName);
        for (const auto& r : result.pretraining)
            if (r.cancelled) {
                result.fineTuning.cancelled = true;
                return result;
            }
    }

    const int batch = int(std::min<std::size_t>(std::size_t(config.train.batch), std::max<std::size_t>(1, tr.frames.size())));
    nn::MlpPass<float> pass(model.net, batch, threads);
    Eigen::MatrixXf xb(tr.windowSize(), batch), yb(3, batch), dOut;
    Rng dropRng(seed, kDropoutTag);
    nn::TrainingProblem problem;
    problem.nets = {&model.net};
    problem.trainFrames = Eigen::Index(tr.frames.size());
    problem.batchStep = [&](const std::vector<Eigen::Index>& b, std::vector<nn::MlpGradients<float>>& grads) {
        const Eigen::Index n = Eigen::Index(b.size());
        tr.gather(b, xb, &yb);
        if (config.inputDropout > 0) dropInputs(xb, n, config.inputDropout, dropRng);
        auto out = pass.forward(xb, 0, n);
        const double loss = nn::mseLoss<float>(out, yb.leftCols(n), &dOut);
        pass.backward(dOut, grads[0]);
        return loss;
    };
    const SideBySide validTruth = config.stopOn == "local_cca" ? sideBySide(valid) : SideBySide{};
    if (!va.frames.empty() && config.stopOn == "local_cca" && validTruth.truth.cols() >= metric.window)
        problem.validationLoss = [&] {
            const double c = validationLocalCca(model, valid, validTruth, metric, threads);
            return std::isfinite(c) ? 1.0 - c : 1.0;  // no window with enough speech: no information
        };
    else if (!va.frames.empty())
        problem.validationLoss = [&] { return validationMse(model.net, va, threads); };
    result.fineTuning = nn::train(problem, trainOptions(config.train, modelName, seed, hooks));
    return result;
}

// ---- (C) ----------------------------------------------------------------------------------------

PostFilter makePostFilter(const PostFilterConfig& config, uint64_t seed) {
    PostFilter p;
    p.window = config.window;
    p.hop = config.applyHop;
    std::vector<int> sizes{3 * config.window};
    for (int h : config.hidden) sizes.push_back(h);
    p.net = nn::makeAutoencoder(sizes, config.hiddenActivation, config.codeActivation, config.outputActivation, seed);
    return p;
}

namespace {
// Windows of `window` frames every `hop` frames of a 3 × n track as columns of 3·window values
// (frame-major: x0 y0 z0 x1 …, which is the track's own memory layout). The last window is
// always the one ending at the last frame.
std::vector<Eigen::Index> windowStarts(Eigen::Index n, int window, int hop) {
    std::vector<Eigen::Index> s;
    if (n < window) return s;
    for (Eigen::Index i = 0; i + window <= n; i += hop) s.push_back(i);
    if (s.back() != n - window) s.push_back(n - window);
    return s;
}
Eigen::MatrixXf padTo(const Eigen::MatrixXf& m, int window) {
    if (m.cols() >= window) return m;
    Eigen::MatrixXf p(m.rows(), window);
    p.leftCols(m.cols()) = m;
    for (Eigen::Index c = m.cols(); c < window; ++c)
        p.col(c) = m.cols() ? Eigen::VectorXf(m.col(m.cols() - 1)) : Eigen::VectorXf::Zero(m.rows());
    return p;
}
}  // namespace

Eigen::MatrixXf PostFilter::apply(const Eigen::MatrixXf& motionIn, int threads) const {
    const Eigen::Index n0 = motionIn.cols();
    if (n0 == 0) return motionIn;
    const Eigen::MatrixXf x = padTo(motion.apply(motionIn), window);
    const Eigen::Index n = x.cols();
    const auto starts = windowStarts(n, window, hop);
    Eigen::MatrixXf sum = Eigen::MatrixXf::Zero(3, n);
    Eigen::VectorXf count = Eigen::VectorXf::Zero(n);
    const std::size_t chunk = 4096;
    Eigen::MatrixXf in(3 * window, Eigen::Index(std::min(chunk, starts.size())));
    for (std::size_t c = 0; c < starts.size(); c += chunk) {
        const std::size_t m = std::min(chunk, starts.size() - c);
        for (std::size_t i = 0; i < m; ++i)
            in.col(Eigen::Index(i)) = Eigen::Map<const Eigen::VectorXf>(x.data() + 3 * starts[c + i], 3 * window);
        const Eigen::MatrixXf out = net.reconstruct(in.leftCols(Eigen::Index(m)), threads);
        for (std::size_t i = 0; i < m; ++i) {
            const Eigen::Index s = starts[c + i];
            sum.middleCols(s, window) += Eigen::Map<const Eigen::MatrixXf>(out.col(Eigen::Index(i)).data(), 3, window);
            count.segment(s, window).array() += 1.0f;
        }
    }
    Eigen::MatrixXf filtered = sum.array().rowwise() / count.transpose().array();
    return denormalise(motion, filtered.leftCols(n0));
}

std::vector<nn::TrainResult> trainPostFilter(PostFilter& model, const std::vector<SequenceView>& train,
                                             const std::vector<SequenceView>& valid, const PostFilterConfig& config,
                                             uint64_t seed, const TrainHooks& hooks) {
    // The motion normaliser comes from all training frames (the filter sees whole tracks).
    {
        Eigen::Index total = 0;
        for (const auto& s : train) total += s.motion->cols();
        Eigen::MatrixXf all(3, total);
        Eigen::Index j = 0;
        for (const auto& s : train) {
            all.middleCols(j, s.motion->cols()) = *s.motion;
            j += s.motion->cols();
        }
        if (total == 0) throw std::invalid_argument("post-filter: no training motion");
        model.motion = Normaliser::fit(all, {});
    }
    auto windows = [&](const std::vector<SequenceView>& seqs, int hop) {
        std::vector<Eigen::MatrixXf> norm;
        Eigen::Index count = 0;
        for (const auto& s : seqs) {
            norm.push_back(padTo(model.motion.apply(*s.motion), model.window));
            count += Eigen::Index(windowStarts(norm.back().cols(), model.window, hop).size());
        }
        Eigen::MatrixXf w(3 * model.window, count);
        Eigen::Index j = 0;
        for (const auto& x : norm)
            for (Eigen::Index s : windowStarts(x.cols(), model.window, hop))
                w.col(j++) = Eigen::Map<const Eigen::VectorXf>(x.data() + 3 * s, 3 * model.window);
        return w;
    };
    const Eigen::MatrixXf w = windows(train, config.trainHop), wv = windows(valid, config.trainHop);
    const double noise = config.corruption == "jitter" ? config.jitter : 0.0;
    std::vector<nn::TrainResult> results;
    if (config.train.pretrainEpochs > 0) {
        TrainingConfig t = config.train;
        t.epochs = t.pretrainEpochs;
        results = nn::pretrainAutoencoder(model.net, w, wv.cols() ? &wv : nullptr, trainOptions(t, "pretrain postfilter", seedFor(seed, kPretrainTag), hooks),
                                          noise);
        for (const auto& r : results)
            if (r.cancelled) return results;
    }
    results.push_back(nn::trainAutoencoder(model.net, w, wv.cols() ? &wv : nullptr,
                                           trainOptions(config.train, "postfilter", seedFor(seed, kFineTuneTag), hooks), noise));
    return results;
}

// ---- files ----------------------------------------------------------------------------------------

namespace {

void putNormaliser(ModelFile& f, const std::string& prefix, const Normaliser& n) {
    f.vectors[prefix + "_mean"] = n.mean;
    f.vectors[prefix + "_scale"] = n.scale;
}

const std::string& text(const ModelFile& f, const std::string& file, const std::string& key) {
    auto it = f.texts.find(key);
    if (it == f.texts.end()) failInput(file, "entry " + key, "missing (not a headmotion model of this kind?)");
    return it->second;
}
double textNumber(const ModelFile& f, const std::string& file, const std::string& key) {
    const std::string& s = text(f, file, key);
    try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
        return v;
    } catch (const std::exception&) {
        failInput(file, "entry " + key, "not a number: \"" + s.substr(0, 40) + "\"");
    }
}
void checkKind(const ModelFile& f, const std::string& file, const std::string& kind) {
    const std::string& k = text(f, file, "kind");
    if (k != kind) failInput(file, "entry kind", "is a " + k + " model, expected a " + kind + " model");
}
const nn::Mlp& net(const ModelFile& f, const std::string& file, const std::string& key) {
    auto it = f.nets.find(key);
    if (it == f.nets.end() || it->second.layers.empty()) failInput(file, "entry " + key, "missing network");
    return it->second;
}
Normaliser getNormaliser(const ModelFile& f, const std::string& file, const std::string& prefix, Eigen::Index dims) {
    Normaliser n;
    for (const char* part : {"_mean", "_scale"}) {
        auto it = f.vectors.find(prefix + part);
        if (it == f.vectors.end()) failInput(file, "entry " + prefix + part, "missing");
        if (it->second.size() != dims)
            failInput(file, "entry " + prefix + part,
                      "has " + std::to_string(it->second.size()) + " values, expected " + std::to_string(dims));
        if (!it->second.allFinite()) failInput(file, "entry " + prefix + part, "holds NaN or Inf");
        (std::string(part) == "_mean" ? n.mean : n.scale) = it->second;
    }
    return n;
}
void checkChain(const std::string& file, const std::string& what, int out, int in) {
    if (out != in)
        failInput(file, "entry " + what, "layer sizes do not fit (" + std::to_string(out) + " vs " + std::to_string(in) + ")");
}

}  // namespace

ModelFile toModelFile(const WaveformEmbedder& m) {
    ModelFile f;
    f.texts["kind"] = "embedder";
    f.texts["name"] = m.name;
    f.texts["alpha"] = number(m.alpha);
    f.texts["mu_law"] = number(m.muLaw);
    f.nets["encoder"] = m.net.encoder;
    f.nets["decoder"] = m.net.decoder;
    putNormaliser(f, "input", m.input);
    putNormaliser(f, "motion", m.motion);
    if (!m.ccaFilter.layers.empty()) f.nets["cca_filter"] = m.ccaFilter;
    return f;
}

ModelFile toModelFile(const ContextRegressor& m) {
    ModelFile f;
    f.texts["kind"] = "regressor";
    f.texts["feature"] = m.feature;
    f.texts["context"] = std::to_string(m.context);
    f.nets["regression"] = m.net;
    putNormaliser(f, "input", m.input);
    putNormaliser(f, "target", m.target);
    return f;
}

ModelFile toModelFile(const PostFilter& m) {
    ModelFile f;
    f.texts["kind"] = "postfilter";
    f.texts["window"] = std::to_string(m.window);
    f.texts["hop"] = std::to_string(m.hop);
    f.nets["encoder"] = m.net.encoder;
    f.nets["decoder"] = m.net.decoder;
    putNormaliser(f, "motion", m.motion);
    return f;
}

WaveformEmbedder embedderFromFile(const ModelFile& f, const std::string& file) {
    checkKind(f, file, "embedder");
    WaveformEmbedder m;
    m.name = text(f, file, "name");
    m.alpha = textNumber(f, file, "alpha");
    // Version 1 files written before companding existed have no mu_law entry: linear samples.
    m.muLaw = f.texts.count("mu_law") ? textNumber(f, file, "mu_law") : 0.0;
    if (m.muLaw < 0 || m.muLaw > 1e6) failInput(file, "entry mu_law", "out of range [0, 1e6]");
    m.net.encoder = net(f, file, "encoder");
    m.net.decoder = net(f, file, "decoder");
    checkChain(file, "decoder", m.net.encoder.outputSize(), m.net.decoder.inputSize());
    checkChain(file, "decoder", m.net.decoder.outputSize(), m.net.encoder.inputSize());
    if (m.net.encoder.inputSize() != kFrameLength)
        failInput(file, "entry encoder", "takes " + std::to_string(m.net.encoder.inputSize()) + " inputs, expected " +
                                             std::to_string(kFrameLength) + " waveform samples");
    m.input = getNormaliser(f, file, "input", kFrameLength);
    m.motion = getNormaliser(f, file, "motion", 3);
    if (f.nets.count("cca_filter")) {  // absent: no CCA context
        m.ccaFilter = net(f, file, "cca_filter");
        const auto& l = m.ccaFilter.layers;
        if (l.size() != 1 || l[0].outputSize() != m.net.encoder.outputSize() || l[0].inputSize() % 2 != 1 ||
            contextOf(l[0]) > kMaxCcaContextFrames || l[0].activation != nn::Activation::Linear)
            failInput(file, "entry cca_filter", "is not a linear filter of the " + std::to_string(m.net.encoder.outputSize()) +
                                                    " bottleneck units over an odd number of frames (at most " +
                                                    std::to_string(2 * kMaxCcaContextFrames + 1) + ")");
    }
    return m;
}

ContextRegressor regressorFromFile(const ModelFile& f, const std::string& file) {
    checkKind(f, file, "regressor");
    ContextRegressor m;
    m.feature = text(f, file, "feature");
    const double c = textNumber(f, file, "context");
    if (c < 0 || c > 1000 || c != std::floor(c)) failInput(file, "entry context", "out of range");
    m.context = int(c);
    m.net = net(f, file, "regression");
    if (m.net.outputSize() != 3) failInput(file, "entry regression", "does not output 3 rotation components");
    const int span = 2 * m.context + 1;
    if (m.net.inputSize() % span != 0)
        failInput(file, "entry regression", "input size " + std::to_string(m.net.inputSize()) + " is not a multiple of " +
                                                std::to_string(span) + " context frames");
    m.input = getNormaliser(f, file, "input", m.net.inputSize() / span);
    m.target = getNormaliser(f, file, "target", 3);
    return m;
}

PostFilter postFilterFromFile(const ModelFile& f, const std::string& file) {
    checkKind(f, file, "postfilter");
    PostFilter m;
    const double w = textNumber(f, file, "window"), h = textNumber(f, file, "hop");
    if (w < 2 || w > 100000 || w != std::floor(w)) failInput(file, "entry window", "out of range");
    if (h < 1 || h > w || h != std::floor(h)) failInput(file, "entry hop", "out of range");
    m.window = int(w);
    m.hop = int(h);
    m.net.encoder = net(f, file, "encoder");
    m.net.decoder = net(f, file, "decoder");
    checkChain(file, "decoder", m.net.encoder.outputSize(), m.net.decoder.inputSize());
    checkChain(file, "decoder", m.net.decoder.outputSize(), m.net.encoder.inputSize());
    if (m.net.encoder.inputSize() != 3 * m.window) failInput(file, "entry encoder", "input size is not 3 × window");
    m.motion = getNormaliser(f, file, "motion", 3);
    return m;
}

void saveModels(const std::string& dir, const ModelSet& models) {
    namespace fs = std::filesystem;
    ensureDirectory(dir);
    auto save = [&](const std::string& file, const ModelFile& f) {
        ModelFile g = f;
        g.texts["config"] = models.configJson;
        saveModelFile(dir + "/" + file, g);
        exportNpz(dir + "/" + fs::path(file).replace_extension(".npz").string(), g);
    };
    for (const auto& [name, m] : models.embedders) save(embedderFileName(name), toModelFile(m));
    for (const auto& [name, m] : models.regressors) save(regressorFileName(name), toModelFile(m));
    if (models.hasPostfilter) save(postfilterFileName(), toModelFile(models.postfilter));
    if (models.hasPretrained) save(pretrainedFileName(), toModelFile(models.pretrained));
    writeFileAtomically(dir + "/config.json", [&](std::ostream& o) { o << models.configJson; });
}

ModelSet loadModels(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) failInput(dir, "", "not a models folder (expected the DIR/models of an experiment)");
    ModelSet m;
    auto load = [&](const std::string& file) -> std::optional<ModelFile> {
        const std::string path = dir + "/" + file;
        if (!fs::exists(path, ec)) return std::nullopt;
        return loadModelFile(path);
    };
    for (const std::string& name : embedderIds())
        if (auto f = load(embedderFileName(name))) {
            m.embedders[name] = embedderFromFile(*f, dir + "/" + embedderFileName(name));
            m.configJson = f->texts.count("config") ? f->texts.at("config") : m.configJson;
        }
    for (const std::string& name : regressionIds())
        if (auto f = load(regressorFileName(name))) m.regressors[name] = regressorFromFile(*f, dir + "/" + regressorFileName(name));
    if (auto f = load(postfilterFileName())) {
        m.postfilter = postFilterFromFile(*f, dir + "/" + postfilterFileName());
        m.hasPostfilter = true;
    }
    if (auto f = load(pretrainedFileName())) {
        m.pretrained = embedderFromFile(*f, dir + "/" + pretrainedFileName());
        m.hasPretrained = true;
    }
    if (m.regressors.empty()) failInput(dir, "", "no regression model (" + regressorFileName("*") + ") in this folder");
    return m;
}


Eigen::MatrixXf systemFeatures(const ModelSet& models, const std::string& system, const Signal& mono4k, int threads) {
    if (system == "mfcc") return mfcc39(mono4k);
    auto it = models.embedders.find(system);
    if (it == models.embedders.end())
        throw UsageError("no " + system + " embedder (" + embedderFileName(system) + ") in the models folder");
    return it->second.embed(waveformFrames(mono4k), threads);
}

Eigen::MatrixXf predictMotion(const ModelSet& models, const std::string& system, const Signal& mono4k, bool postfilter,
                              int threads) {
    auto it = models.regressors.find(system);
    if (it == models.regressors.end())
        throw UsageError("no regression model for system '" + system + "' (" + regressorFileName(system) + ") in the models folder");
    const Eigen::MatrixXf f = systemFeatures(models, system, mono4k, threads);
    if (f.rows() != it->second.input.mean.size())
        failInput(regressorFileName(system), "entry input_mean",
                  "expects " + std::to_string(it->second.input.mean.size()) + "-d features, got " + std::to_string(f.rows()));
    Eigen::MatrixXf motion = it->second.predict(f, threads);
    if (postfilter) {
        if (!models.hasPostfilter) throw UsageError("--postfilter: no " + postfilterFileName() + " in the models folder");
        motion = models.postfilter.apply(motion, threads);
    }
    return motion;
}

}  // namespace headmotion
