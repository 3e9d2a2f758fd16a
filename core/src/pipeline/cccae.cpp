// The CCCAE and M_CCCAE at one alpha: the experiment's own and every alpha of the sweep (pipeline.h).
#include "headmotion/pipeline.h"
#include "headmotion/seed.h"
#include "headmotion/systems.h"

namespace headmotion {

CccaeTraining trainCccae(const WaveformEmbedder& pretrained, double alpha, const std::vector<CccaePiece>& pieces,
                         const ExperimentConfig& config, const PostFilter* postfilter, const CccaeHooks& hooks) {
    CccaeTraining out;
    out.alpha = alpha;
    const int threads = nn::resolveThreads(hooks.threads);
    auto views = [&](int split, const std::vector<Eigen::MatrixXf>* features) {
        std::vector<SequenceView> v;
        for (std::size_t i = 0; i < pieces.size(); ++i)
            if (pieces[i].split == split) {
                SequenceView s = pieces[i].waveform;
                if (features) s.features = &(*features)[i];
                v.push_back(s);
            }
        return v;
    };
    CccaeState state;
    state.alpha = alpha;
    state.stage = "CCCAE";
    state.cccae = &out.cccae;
    TrainHooks h;
    h.threads = threads;
    h.cancel = hooks.cancel;
    h.onEpoch = [&](const nn::EpochReport& r) {
        if (hooks.onEpoch) hooks.onEpoch(r, state);
    };

    // The CCCAE, fine-tuned at alpha from the pre-trained autoencoder (its weights and normalisers).
    if (hooks.onStage) hooks.onStage("CCCAE (alpha = " + fixedText(alpha, 2) + "): fine-tuning");
    out.cccae.name = "cccae";
    out.cccae.alpha = alpha;
    out.embedder = trainEmbedder(out.cccae, views(kTrain, nullptr), views(kValid, nullptr), config.cccae,
                                 seedFor(config.seed, seed_tag::kCccaeFineTune, alpha), h, &pretrained);
    if (out.embedder.fineTuning.cancelled) {
        out.cancelled = true;
        return out;
    }
    out.training.push_back(trainingLine("cccae", out.embedder, config.cccae));
    out.features.resize(pieces.size());
    for (std::size_t i = 0; i < pieces.size(); ++i) out.features[i] = out.cccae.embed(*pieces[i].waveform.features, threads);

    // M_CCCAE on the new W_CCCAE, layer-wise pre-trained as the experiment's regressions are.
    if (hooks.onStage) hooks.onStage(systemLabel("cccae") + ": regression on ±" + std::to_string(config.regression.context) + " frames");
    const auto tr = views(kTrain, &out.features), va = views(kValid, &out.features);
    out.regressor = makeRegressor(config.regression, "cccae", int(out.features.front().rows()),
                                  seedFor(config.seed, seed_tag::kCccaeRegressorInit, alpha));
    state.stage = "regression";
    state.regressor = &out.regressor;
    state.features = &out.features;
    out.regression = trainRegressor(out.regressor, tr, va, config.regression, seedFor(config.seed, seed_tag::kCccaeRegressorTrain, alpha), h,
                                    "M_cccae", config.metrics);
    if (out.regression.fineTuning.cancelled) {
        out.cancelled = true;
        return out;
    }
    out.training.push_back(trainingLine("M_cccae", out.regression, config.regression));

    // Every piece predicted, as the experiment evaluates them.
    out.predictions.resize(pieces.size());
    if (postfilter) out.postfiltered.resize(pieces.size());
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        out.predictions[i] = out.regressor.predict(out.features[i], threads);
        if (postfilter) out.postfiltered[i] = postfilter->apply(out.predictions[i], threads);
    }
    return out;
}

}  // namespace headmotion
