// The alpha sweep: every alpha from the same start, saved (alpha_sweep.h).
#include "headmotion/alpha_sweep.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/plot.h"
#include "headmotion/seed.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion {

namespace fs = std::filesystem;

namespace {

std::string exact(double v) {
    if (!std::isfinite(v)) return "nan";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

}  // namespace

// ---- the data -----------------------------------------------------------------------------------

AlphaSweepData loadAlphaSweepData(const ExperimentFolder& folder, const std::vector<std::string>& audioOverride) {
    AlphaSweepData data;
    for (std::size_t k = 0; k < folder.takes.size(); ++k)
        data.audio.push_back(k < audioOverride.size() && !audioOverride[k].empty() ? audioOverride[k] : folder.takes[k].audio);
    for (int s = 0; s < kSplitCount; ++s) {
        if (!folder.hasSplit(s)) continue;
        const MotionTrack truth = folder.truth(s);
        Eigen::Index row = 0;
        for (const ExperimentPiece& piece : folder.pieces) {
            if (piece.split != s) continue;
            AlphaSweepPiece p;
            p.take = piece.take;
            p.split = s;
            p.start = piece.start;
            p.motion = truth.rotvec.middleCols(row, piece.frames).cast<float>();
            p.speaking.assign(truth.speaking.begin() + row, truth.speaking.begin() + row + piece.frames);
            row += piece.frames;
            data.pieces.push_back(std::move(p));
        }
    }
    // The waveform frames of each piece from its take's audio.
    for (std::size_t k = 0; k < data.audio.size(); ++k) {
        bool needed = false;
        for (const auto& p : data.pieces) needed |= p.take == int(k);
        if (!needed) continue;
        const Eigen::MatrixXf wave = waveformFrames(loadSpeech(data.audio[k]).analysis);
        for (auto& p : data.pieces) {
            if (p.take != int(k)) continue;
            const Eigen::Index n = p.motion.cols();
            if (p.start + n > wave.cols())
                failInput(data.audio[k], "", "has " + std::to_string(wave.cols()) + " frames, the experiment used " +
                                                 std::to_string(p.start + n) + ": not the take's audio");
            p.waveform = wave.middleCols(p.start, n);
        }
    }
    return data;
}

// ---- the budget -----------------------------------------------------------------------------------

AlphaBudget alphaBudget(const ExperimentConfig& c) {
    AlphaBudget b;
    b.cccaeEpochs = c.cccae.train.epochs;
    b.cccaePatience = c.cccae.train.patience;
    b.regressionLayers = int(c.regression.hidden.size());
    b.regressionPretrainEpochs = c.regression.train.pretrainEpochs;
    b.regressionEpochs = c.regression.train.epochs;
    b.regressionPatience = c.regression.train.patience;
    b.stopOn = c.regression.stopOn;
    return b;
}

int AlphaBudget::totalEpochs() const { return cccaeEpochs + regressionLayers * std::max(0, regressionPretrainEpochs) + regressionEpochs; }

std::string AlphaBudget::describe() const {
    std::string s = "CCCAE fine-tuning <= " + std::to_string(cccaeEpochs) + " epochs (patience " + std::to_string(cccaePatience) + "), M_CCCAE ";
    if (regressionPretrainEpochs > 0)
        s += "layer-wise pre-training " + std::to_string(regressionPretrainEpochs) + " epoch" + (regressionPretrainEpochs == 1 ? "" : "s") +
             " x " + std::to_string(regressionLayers) + " layers, then ";
    return s + "<= " + std::to_string(regressionEpochs) + " epochs (early stopping on the validation " +
           (stopOn == "local_cca" ? "local CCA" : "MSE") + ", patience " + std::to_string(regressionPatience) + ")";
}

// ---- results --------------------------------------------------------------------------------------

const Table2Row* AlphaResult::score(const std::string& system, int split, int take) const {
    for (const auto& r : scores)
        if (r.system == system && r.split == splitName(split) && r.take == take) return &r;
    return nullptr;
}

namespace {

// alpha_sweep.csv: alpha,system,split,take,nmse,local_cca,ci_low,ci_high,local_cca_fit (12
// decimals, as table2.csv; the last column names the local-CCA definition, metrics.h).
void writeSweepRows(const std::string& path, const std::vector<const AlphaResult*>& results, LocalCcaFit fit) {
    writeFileAtomically(path, [&](std::ostream& o) {
        o << "alpha,system,split,take,nmse,local_cca,ci_low,ci_high,local_cca_fit\n";
        for (const AlphaResult* r : results)
            for (const Table2Row& x : r->scores)
                o << alphaText(r->alpha) << "," << x.system << "," << x.split << "," << (x.take >= 0 ? std::to_string(x.take) : "") << ","
                  << fixedText(x.nmse, 12) << "," << fixedText(x.localCca, 12) << "," << fixedText(x.low, 12) << "," << fixedText(x.high, 12)
                  << "," << localCcaFitName(fit) << "\n";
    });
}

// An alpha's own table2.csv: table2.csv's columns (ExperimentFolder::table2 reads it back), every
// digit (%.17g), so a loaded result scores exactly as it did when trained.
void writeAlphaTable2(const std::string& path, const std::vector<Table2Row>& rows) {
    writeFileAtomically(path, [&](std::ostream& o) {
        o << "system,split,take,nmse,local_cca,global_cca,ci_low,ci_high,p_value,windows\n";
        for (const Table2Row& x : rows)
            o << x.system << "," << x.split << "," << (x.take >= 0 ? std::to_string(x.take) : "") << "," << exact(x.nmse) << ","
              << exact(x.localCca) << "," << exact(x.globalCca) << "," << exact(x.low) << "," << exact(x.high) << "," << exact(x.pValue) << ","
              << x.windows << "\n";
    });
}

// The start of a progress report from an epoch's report.
AlphaProgress progressOf(const nn::EpochReport& r, double alpha, int index, int count, const std::string& stage) {
    AlphaProgress p;
    p.alpha = alpha;
    p.index = index;
    p.count = count;
    p.stage = stage;
    p.model = r.modelName;
    p.epoch = r.epoch;
    p.maxEpochs = r.maxEpochs;
    p.loss = r.trainLoss;
    return p;
}

// The cost of every epoch of an alpha's budget in order (CCCAE, M_CCCAE's layer-wise pre-training
// layer by layer, M_CCCAE) in multiply-adds: 3 forward passes per training frame (forward and
// backward) and one over the validation frames. It weighs the progress, so the time left is not
// counted in CCCAE epochs while most of the time goes to the regression.
std::vector<double> epochCosts(const ExperimentConfig& c, double trainFrames, double validFrames) {
    auto macs = [](const std::vector<int>& s) {
        double m = 0;
        for (std::size_t i = 0; i + 1 < s.size(); ++i) m += double(s[i]) * double(s[i + 1]);
        return m;
    };
    std::vector<int> ae{kFrameLength}, reg{(2 * c.regression.context + 1) * c.cccae.bottleneck};
    ae.insert(ae.end(), c.cccae.encoderHidden.begin(), c.cccae.encoderHidden.end());
    ae.push_back(c.cccae.bottleneck);
    ae.insert(ae.end(), c.cccae.encoderHidden.rbegin(), c.cccae.encoderHidden.rend());
    ae.push_back(kFrameLength);
    reg.insert(reg.end(), c.regression.hidden.begin(), c.regression.hidden.end());
    reg.push_back(3);
    std::vector<double> out(std::size_t(std::max(0, c.cccae.train.epochs)), macs(ae) * (3 * trainFrames + validFrames));
    const double pretrainFrames = std::min(trainFrames, double(c.regression.pretrainFrames));
    for (std::size_t l = 0; l < c.regression.hidden.size(); ++l)
        for (int e = 0; e < c.regression.train.pretrainEpochs; ++e) out.push_back(3 * pretrainFrames * 2 * double(reg[l]) * double(reg[l + 1]));
    for (int e = 0; e < c.regression.train.epochs; ++e) out.push_back(macs(reg) * (3 * trainFrames + validFrames));
    return out;
}

}  // namespace

// ---- the sweep ------------------------------------------------------------------------------------

std::vector<double> parseAlphaList(const std::string& text, const std::string& what) {
    std::vector<double> out;
    std::vector<long> keys;
    std::size_t start = 0;
    for (int item = 1;; ++item) {
        const std::size_t comma = text.find(',', start);
        std::string s = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        s.erase(0, s.find_first_not_of(" \t"));
        s.erase(s.find_last_not_of(" \t") + 1);
        char* end = nullptr;
        const double v = s.empty() ? std::nan("") : std::strtod(s.c_str(), &end);
        const std::string place = "item " + std::to_string(item);
        if (s.empty() || *end != '\0' || !std::isfinite(v)) failInput(what, place, "'" + s + "' is not a number (e.g. --alpha 0,0.5,1,2)");
        if (v < 0 || v > 100) failInput(what, place, "alpha " + s + " is outside 0-100");
        if (std::find(keys.begin(), keys.end(), alphaKey(v)) == keys.end()) {
            keys.push_back(alphaKey(v));
            out.push_back(v);
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

namespace {

// What an alpha result was trained from and must match to be reused: the experiment's seed and
// config.json without the keys that cannot change a number (threads: results are identical at
// every thread count; format_version).
nlohmann::json trainedWith(const ExperimentConfig& config) {
    nlohmann::json j = nlohmann::json::parse(configJson(config));
    j.erase("threads");
    j.erase("format_version");
    return j;
}

// The local-CCA fit a recorded config scored under: a config without one predates the choice,
// when every local CCA was refitted per window.
std::string scoredFit(const nlohmann::json& config) {
    const auto metrics = config.find("metrics");
    if (metrics == config.end() || !metrics->is_object() || !metrics->contains("local_cca")) return localCcaFitName(LocalCcaFit::kWindow);
    const nlohmann::json& l = (*metrics)["local_cca"];
    return l.is_object() && l.contains("fit") && l["fit"].is_string() ? l["fit"].get<std::string>() : localCcaFitName(LocalCcaFit::kWindow);
}

// A recorded config without what only scores (metrics.local_cca), which trains nothing.
nlohmann::json trainingPart(nlohmann::json config) {
    if (config.is_object() && config.contains("metrics") && config["metrics"].is_object()) config["metrics"].erase("local_cca");
    return config;
}

// Why a saved alpha.json does not match the experiment, "" when it does (its local-CCA fit aside).
std::string trainedOtherwise(const nlohmann::json& saved, const ExperimentConfig& config) {
    if (!saved.contains("seed") || !saved.contains("config")) return "it does not record the seed and config it was trained with";
    if (!saved["seed"].is_number_unsigned() || saved["seed"].get<uint64_t>() != config.seed)
        return "it was trained with seed " + saved["seed"].dump() + ", the experiment's is " + std::to_string(config.seed);
    if (trainingPart(saved["config"]) != trainingPart(trainedWith(config))) return "it was trained with another config";
    return "";
}

}  // namespace

AlphaSweep::AlphaSweep(ExperimentFolder folder, int threads, const std::vector<std::string>& audio, std::optional<LocalCcaFit> fit)
    : folder_(std::move(folder)), metrics_(folder_.config.metrics), audio_(audio) {
    if (fit) metrics_.fit = *fit;
    threads_ = nn::resolveThreads(threads > 0 ? threads : folder_.config.threads);
    if (!folder_.foldsIn(kTest).empty())  // experiment.h: K models, none of them this folder's
        failInput(folder_.paths.config(), "", "a cross-validation (" + folder_.split +
                                                  ") has one model per fold: sweep alpha in one fold's folder, folds/fold<k>");
    models_ = loadModels(folder_.paths.models());
    if (models_.hasPretrained) {
        pretrained_ = std::make_unique<WaveformEmbedder>(models_.pretrained);
        pretrainedSaved_ = true;
    }
    for (int s = 0; s < kSplitCount; ++s)
        if (folder_.hasSplit(s)) {
            truth_[s] = folder_.truth(s);
            // The experiment held the motion as float32: the same values, to the bit.
            truth_[s].rotvec = truth_[s].rotvec.cast<float>().cast<double>();
        }
    loadSaved();
}

void AlphaSweep::ensureData() {
    if (!dataLoaded_) data_ = loadAlphaSweepData(folder_, audio_);
    dataLoaded_ = true;
}

AlphaSweep::~AlphaSweep() = default;

std::string AlphaSweep::startsFrom() const {
    if (pretrainedSaved_) return "the pre-trained autoencoder (models/" + pretrainedFileName() + ")";
    return "the pre-trained autoencoder (recomputed from seed " + std::to_string(folder_.config.seed) +
           ": the folder predates models/" + pretrainedFileName() + ")";
}

std::vector<Eigen::Index> AlphaSweep::rowsOf(int split, int take) const {
    std::vector<Eigen::Index> rows;
    const MotionTrack& t = truth_[std::size_t(split)];
    for (Eigen::Index i = 0; i < t.frames(); ++i)
        if (take < 0 || t.take[std::size_t(i)] == take) rows.push_back(i);
    return rows;
}

void AlphaSweep::loadSaved() {
    const std::string root = folder_.paths.alphaRoot();
    std::error_code ec;
    if (!fs::exists(root, ec)) return;
    if (!fs::is_directory(root, ec)) failInput(root, "", "not a folder (DIR/alpha holds the alpha sweep's results)");
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(root, ec))
        if (e.path().filename().string().rfind('.', 0) != 0 && e.is_directory(ec)) dirs.push_back(e.path());
    if (ec) failInput(root, "", "cannot be listed: " + ec.message());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& path : dirs) {
        const std::string dir = path.string(), name = path.filename().string();
        char* end = nullptr;
        const double alpha = std::strtod(name.c_str(), &end);
        if (name.empty() || *end != '\0' || !std::isfinite(alpha) || alpha < 0 || alpha > 100 || alphaText(alpha) != name)
            failInput(dir, "", "not an alpha result (DIR/alpha/<alpha>, e.g. alpha/0.5): remove or rename it");
        auto r = std::make_unique<AlphaResult>();
        r->alpha = alpha;
        r->saved = true;
        std::string savedFit;  // what its table2.csv was scored under
        const std::string infoPath = dir + "/alpha.json";
        if (!fs::is_regular_file(infoPath, ec)) failInput(infoPath, "", "missing: the alpha folder is incomplete (remove it to train that alpha again)");
        try {
            const nlohmann::json j = nlohmann::json::parse(readTextFile(infoPath, std::size_t(1) << 20, "alpha.json"));
            if (!j.is_object() || !j.contains("alpha") || !j["alpha"].is_number()) failInput(infoPath, "key alpha", "missing");
            if (alphaKey(j["alpha"].get<double>()) != alphaKey(alpha)) failInput(infoPath, "key alpha", "does not match the folder's name");
            r->alpha = j["alpha"].get<double>();
            const std::string otherwise = trainedOtherwise(j, folder_.config);
            if (!otherwise.empty()) {
                stale_[alphaKey(alpha)] = otherwise;
                continue;
            }
            savedFit = scoredFit(j["config"]);
            if (j.contains("threads") && j["threads"].is_number_integer()) r->threads = j["threads"];
            if (j.contains("seconds") && j["seconds"].is_number()) r->seconds = j["seconds"];
            if (j.contains("started_from") && j["started_from"].is_string()) r->startedFrom = j["started_from"];
            if (j.contains("training") && j["training"].is_array())
                for (const auto& line : j["training"])
                    if (line.is_string()) r->training.push_back(line);
        } catch (const nlohmann::json::exception& e) {
            failInput(infoPath, "", std::string("not JSON: ") + e.what());
        }
        const ModelSet m = loadModels(ExperimentPaths{dir}.models());
        if (!m.embedders.count("cccae") || !m.regressors.count("cccae"))
            failInput(ExperimentPaths{dir}.models(), "", "needs " + embedderFileName("cccae") + " and " + regressorFileName("cccae"));
        r->cccae = m.embedders.at("cccae");
        r->regressor = m.regressors.at("cccae");
        ExperimentFolder inside = folder_;  // the alpha folder holds predictions/ as the experiment does
        inside.paths.dir = dir;
        for (int s = 0; s < kSplitCount; ++s)
            if (folder_.hasSplit(s))
                for (const std::string& system : alphaSystemIds())
                    if (system == "cccae" || models_.hasPostfilter)
                        r->predictions[s][system] = inside.prediction(system, s).rotvec.cast<float>();
        if (!fs::exists(inside.paths.table2(), ec)) failInput(inside.paths.table2(), "", "missing: the alpha folder is incomplete (remove it to train that alpha again)");
        r->scores = inside.table2();
        if (savedFit != localCcaFitName(metrics_.fit)) {
            r->scores = score(r->predictions);
            rescored_[alphaKey(alpha)] = savedFit;
        }
        results_[alphaKey(alpha)] = std::move(r);
    }
}

const AlphaResult* AlphaSweep::find(double alpha) const {
    auto it = results_.find(alphaKey(alpha));
    return it == results_.end() ? nullptr : it->second.get();
}

std::vector<const AlphaResult*> AlphaSweep::results() const {
    std::vector<const AlphaResult*> out;
    for (const auto& [key, r] : results_) out.push_back(r.get());
    return out;
}

const AlphaResult* AlphaSweep::result(double alpha, const AlphaSweepHooks& hooks) {
    const auto r = run({alpha}, hooks);
    return r.empty() ? nullptr : r.front();
}

std::vector<const AlphaResult*> AlphaSweep::run(const std::vector<double>& alphas, const AlphaSweepHooks& hooks, bool writeSweepFiles) {
    for (double a : alphas)
        if (!(a >= 0 && a <= 100)) failInput("alpha", "", fixedText(a, 3) + " is outside 0-100");
    // The run shell over the experiment folder, keeping all it does not write: each trained
    // alpha goes into place once saved, the sweep's files and its log at the end.
    ExperimentOptions shellOptions;
    shellOptions.outDir = folder_.paths.dir;
    shellOptions.cancel = hooks.cancel;
    shellOptions.log = hooks.onLog;
    RunShell shell(shellOptions, int(alphas.size()) + (writeSweepFiles ? 1 : 0), Staging::Keep, &ExperimentPaths::alphaSweepLog);
    std::vector<const AlphaResult*> out;
    double trainedSeconds = 0;
    int trained = 0, toTrain = 0;
    for (double a : alphas) toTrain += find(a) ? 0 : 1;
    try {
        for (std::size_t i = 0; i < alphas.size(); ++i) {
            // The experiment's own alpha keeps its exact value; any other counts to the thousandth.
            const double alpha = alphaKey(alphas[i]) == alphaKey(experimentAlpha()) ? experimentAlpha() : double(alphaKey(alphas[i])) / 1000.0;
            shell.stage("alpha " + alphaText(alpha));
            if (const AlphaResult* r = find(alpha)) {
                const auto rescored = rescored_.find(alphaKey(alpha));
                shell.log("alpha " + alphaText(alpha) + ": saved in " + folder_.paths.alphaDir(alpha) + " (not trained again)" +
                          (rescored == rescored_.end() ? std::string()
                                                       : ", scored there under local CCA fit '" + rescored->second + "', rescored under '" +
                                                             localCcaFitName(metrics_.fit) + "'"));
                out.push_back(r);
                continue;
            }
            if (auto st = stale_.find(alphaKey(alpha)); st != stale_.end())
                shell.log("alpha " + alphaText(alpha) + ": " + folder_.paths.alphaDir(alpha) + " not reused: " + st->second + "; training again");
            const AlphaResult* r = train(shell, alpha, hooks, int(i), int(alphas.size()), toTrain - trained - 1, trained ? trainedSeconds / trained : -1);
            if (!r) return out;  // cancelled: the alphas before it are in place, nothing else
            trainedSeconds += r->seconds;
            ++trained;
            out.push_back(r);
        }
        if (writeSweepFiles) {
            shell.stage("writing alpha_sweep.csv and figures/alpha_sweep.pdf, .svg, .png");
            writeSweep(ExperimentPaths{shell.dir()});
        }
        shell.publish();
    } catch (const Cancelled&) {
        // Between alphas or before the sweep's files: what is in place stays, nothing else.
    }
    return out;
}

const WaveformEmbedder& AlphaSweep::pretrained(RunShell& shell, double alpha, const AlphaSweepHooks& hooks, int index, int count) {
    static const WaveformEmbedder none;
    if (pretrained_) return *pretrained_;
    ensureData();
    shell.log(folder_.paths.models() + "/" + pretrainedFileName() + " missing: recomputing the layer-wise pre-training from seed " +
              std::to_string(folder_.config.seed));
    std::vector<SequenceView> train, valid;
    for (const auto& p : data_.pieces)
        if (p.split == kTrain || p.split == kValid) (p.split == kTrain ? train : valid).push_back({&p.waveform, &p.motion, &p.speaking});
    TrainHooks h;
    h.threads = threads_;
    h.cancel = hooks.cancel;
    h.onEpoch = [&](const nn::EpochReport& r) {
        if (!hooks.onProgress) return;
        AlphaProgress p = progressOf(r, alpha, index, count, "pre-training");
        p.line = "pre-training the waveform autoencoder (" + r.modelName + " epoch " + std::to_string(r.epoch) + "/" +
                 std::to_string(r.maxEpochs) + ")";
        hooks.onProgress(p);
    };
    PretrainedAutoencoder p = pretrainWaveformAutoencoder(folder_.config, train, valid, h);
    if (p.cancelled) return none;
    pretrained_ = std::make_unique<WaveformEmbedder>(std::move(p.model));
    return *pretrained_;
}

std::unique_ptr<AlphaResult> AlphaSweep::collect(double alpha, CccaeTraining&& t) const {
    auto r = std::make_unique<AlphaResult>();
    r->alpha = alpha;
    r->threads = threads_;
    r->startedFrom = pretrainedSaved_ ? "models/" + pretrainedFileName() : "pre-training recomputed from seed " + std::to_string(folder_.config.seed);
    r->training = t.training;
    r->cccae = std::move(t.cccae);
    r->regressor = std::move(t.regressor);
    // Each split's rows: its pieces in the CSV's order (data_ is ordered so).
    for (int s = 0; s < kSplitCount; ++s) {
        if (!folder_.hasSplit(s)) continue;
        for (const std::string& system : alphaSystemIds()) {
            const std::vector<Eigen::MatrixXf>& per = system == "cccae" ? t.predictions : t.postfiltered;
            if (per.empty()) continue;
            Eigen::MatrixXf m(3, folder_.frames(s));
            Eigen::Index j = 0;
            for (std::size_t i = 0; i < data_.pieces.size(); ++i)
                if (data_.pieces[i].split == s) {
                    m.middleCols(j, per[i].cols()) = per[i];
                    j += per[i].cols();
                }
            r->predictions[s][system] = std::move(m);
        }
    }
    r->scores = score(r->predictions);
    return r;
}

std::vector<Table2Row> AlphaSweep::score(const std::array<std::map<std::string, Eigen::MatrixXf>, kSplitCount>& predictions) const {
    // The pipeline's scorer over every split's pieces together (the train split is where local
    // CCA's 'train' fit comes from), pooled and per take.
    std::vector<ScoredStretch> all;
    for (int s = 0; s < kSplitCount; ++s)
        if (folder_.hasSplit(s))
            for (ScoredStretch& piece : stretches(s, &predictions[std::size_t(s)])) all.push_back(std::move(piece));
    if (all.empty()) return {};
    std::vector<std::string> systems;
    for (const auto& [system, m] : all.front().predictions) systems.push_back(system);
    return scoreTable2(all, splitBlocks(all), systems, metrics_);
}

// Saved complete or not at all: written in the run shell's staged folder, then put in place
// whole (an earlier folder of that alpha, trained otherwise, is replaced). Returns where.
std::string AlphaSweep::save(RunShell& shell, const AlphaResult& r, const std::string& budget) const {
    const ExperimentPaths staged{shell.dir()};
    const std::string dir = staged.alphaDir(r.alpha);
    const ExperimentPaths files{dir};
    ensureDirectory(files.predictionsDir());
    ExperimentConfig c = folder_.config;
    c.cccae.alpha = r.alpha;
    c.threads = 0;  // the models do not depend on it, so their files do not either
    ModelSet m;
    m.configJson = configJson(c);
    m.embedders["cccae"] = r.cccae;
    m.regressors["cccae"] = r.regressor;
    saveModels(files.models(), m);
    for (int s = 0; s < kSplitCount; ++s)
        if (folder_.hasSplit(s)) {
            MotionTrack track = truth_[s];  // the ground truth's time, speaking and take columns
            for (const auto& [system, pred] : r.predictions[s]) {
                track.rotvec = pred.cast<double>();
                writeMotionCsv(files.prediction(system, s), track);
            }
        }
    writeAlphaTable2(files.table2(), r.scores);
    nlohmann::ordered_json j;
    j["alpha"] = r.alpha;
    j["seed"] = folder_.config.seed;
    ExperimentConfig scored = folder_.config;  // the models' own config.json keeps the experiment's fit
    scored.metrics = metrics_;
    j["config"] = trainedWith(scored);
    j["threads"] = threads_;
    j["seconds"] = r.seconds;
    j["started_from"] = r.startedFrom;
    j["budget"] = budget;
    j["training"] = r.training;
    writeFileAtomically(dir + "/alpha.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
    shell.publish(fs::path(dir).lexically_relative(shell.dir()).string());
    return folder_.paths.alphaDir(r.alpha);
}

const AlphaResult* AlphaSweep::train(RunShell& shell, double alpha, const AlphaSweepHooks& hooks, int index, int count, int remainingAfter,
                                     double secondsPerAlpha) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    ensureData();
    const WaveformEmbedder& start = pretrained(shell, alpha, hooks, index, count);
    if (hooks.cancel && hooks.cancel->load()) return nullptr;
    const auto tTrain = Clock::now();
    const AlphaBudget budget = alphaBudget(folder_.config);
    const int total = std::max(1, budget.totalEpochs());
    // Epochs done of this alpha's budget: each part counts from where the budget puts it (early
    // stopping ends a part sooner), each epoch weighted by its cost.
    double trainFrames = 0, validFrames = 0;
    for (const auto& p : data_.pieces)
        if (p.split == kTrain) trainFrames += double(std::count_if(p.speaking.begin(), p.speaking.end(), [](uint8_t m) { return m != 0; }));
        else if (p.split == kValid) validFrames += double(p.motion.cols());
    std::vector<double> costDone{0};
    for (double c : epochCosts(folder_.config, trainFrames, validFrames)) costDone.push_back(costDone.back() + c);
    std::string part;
    int partStart = 0, partDone = 0;
    CccaeHooks ah;
    ah.threads = threads_;
    ah.cancel = hooks.cancel;
    ah.onStage = [&](const std::string& stage) { shell.log("alpha " + alphaText(alpha) + ": " + stage); };
    ah.onEpoch = [&](const nn::EpochReport& r, const CccaeState& state) {
        const bool pretraining = r.modelName.rfind("pretrain", 0) == 0;
        const std::string now = state.stage + (pretraining ? " pre-training" : "");
        if (now != part) {
            part = now;
            partDone = 0;
            partStart = state.stage == "CCCAE" ? 0 : budget.cccaeEpochs + (pretraining ? 0 : budget.regressionLayers * std::max(0, budget.regressionPretrainEpochs));
        }
        ++partDone;
        if (hooks.onEpoch) hooks.onEpoch(r, state);
        if (!hooks.onProgress) return;
        const int limit = state.stage == "CCCAE" ? budget.cccaeEpochs
                          : pretraining          ? budget.regressionLayers * std::max(0, budget.regressionPretrainEpochs)
                                                 : budget.regressionEpochs;
        const int done = std::min(total, partStart + std::min(partDone, std::max(1, limit)));
        const double elapsed = std::chrono::duration<double>(Clock::now() - tTrain).count();
        AlphaProgress p = progressOf(r, alpha, index, count, state.stage);
        p.fraction = costDone.size() == std::size_t(total) + 1 && costDone.back() > 0 ? costDone[std::size_t(done)] / costDone.back()
                                                                                    : double(done) / double(total);
        const double perAlpha = elapsed / p.fraction;
        p.secondsLeft = perAlpha - elapsed + remainingAfter * (secondsPerAlpha > 0 ? secondsPerAlpha : perAlpha);
        std::ostringstream line;
        line << "[alpha " << (index + 1) << "/" << count << "] alpha " << alphaText(alpha) << ": " << r.modelName << " epoch " << r.epoch
             << "/" << r.maxEpochs << ", loss " << fixedText(r.trainLoss, 4) << " | " << int(100 * p.fraction) << " % of this alpha's budget, <= "
             << durationText(p.secondsLeft) << " left";
        p.line = line.str();
        hooks.onProgress(p);
    };
    std::vector<CccaePiece> pieces;
    for (const auto& p : data_.pieces) pieces.push_back({p.split, {&p.waveform, &p.motion, &p.speaking}});
    CccaeTraining t = trainCccae(start, alpha, pieces, folder_.config, postfilter(), ah);
    if (t.cancelled) return nullptr;

    std::unique_ptr<AlphaResult> r = collect(alpha, std::move(t));
    r->seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string final = save(shell, *r, budget.describe());
    stale_.erase(alphaKey(alpha));
    for (const auto& line : r->training) shell.log("alpha " + alphaText(alpha) + ": " + line);
    shell.log("alpha " + alphaText(alpha) + ": trained in " + durationText(r->seconds) + ", saved in " + final);
    const AlphaResult* out = r.get();
    results_[alphaKey(alpha)] = std::move(r);
    return out;
}

std::vector<ScoredStretch> AlphaSweep::stretches(int split, const std::map<std::string, Eigen::MatrixXf>* predictions) const {
    std::vector<ScoredStretch> out;
    const MotionTrack& truth = truth_[std::size_t(split)];
    Eigen::Index row = 0;
    for (const ExperimentPiece& p : folder_.pieces) {
        if (p.split != split) continue;
        ScoredStretch s;
        s.split = split;
        s.take = p.take;
        s.fold = p.fold;
        s.start = p.start;
        s.truth = truth.rotvec.middleCols(row, p.frames);
        s.speaking.assign(truth.speaking.begin() + row, truth.speaking.begin() + row + p.frames);
        if (predictions)
            for (const std::string& system : alphaSystemIds())
                if (auto it = predictions->find(system); it != predictions->end())
                    s.predictions.emplace_back(system, it->second.middleCols(row, p.frames).cast<double>());
        out.push_back(std::move(s));
        row += p.frames;
    }
    return out;
}

std::map<std::string, Eigen::MatrixXf> AlphaSweep::predict(const CccaeState& state, int split, int take) const {
    std::map<std::string, Eigen::MatrixXf> out;
    if (!state.regressor || !state.features) return out;
    const int threads = threads_;
    Eigen::MatrixXf raw(3, folder_.frames(split));
    Eigen::Index j = 0;
    for (std::size_t i = 0; i < data_.pieces.size(); ++i)
        if (data_.pieces[i].split == split) {
            const Eigen::MatrixXf m = state.regressor->predict((*state.features)[i], threads);
            raw.middleCols(j, m.cols()) = m;
            j += m.cols();
        }
    const std::vector<Eigen::Index> rows = rowsOf(split, take);
    Eigen::MatrixXf shown(3, Eigen::Index(rows.size()));
    for (std::size_t c = 0; c < rows.size(); ++c) shown.col(Eigen::Index(c)) = raw.col(rows[c]);
    out["cccae"] = shown;
    if (models_.hasPostfilter) {
        // The post-filter runs over each piece, as the experiment applies it.
        Eigen::MatrixXf filtered(3, raw.cols());
        j = 0;
        for (const auto& p : data_.pieces)
            if (p.split == split) {
                filtered.middleCols(j, p.motion.cols()) = models_.postfilter.apply(raw.middleCols(j, p.motion.cols()), threads);
                j += p.motion.cols();
            }
        for (std::size_t c = 0; c < rows.size(); ++c) shown.col(Eigen::Index(c)) = filtered.col(rows[c]);
        out["cccae_pf"] = shown;
    }
    return out;
}

void AlphaSweep::writeSweep() { run({}, {}, true); }

void AlphaSweep::writeSweep(const ExperimentPaths& into) const {
    const std::vector<const AlphaResult*> all = results();
    writeSweepRows(into.alphaSweep(), all, metrics_.fit);

    // The figure: test local CCA with its interval, and NMSE, against alpha.
    LineChart cca, err;
    cca.title = "Local CCA (test split)";
    cca.xLabel = err.xLabel = "\xCE\xB1 (CCA weight of the CCCAE)";
    cca.yLabel = std::string("local CCA (") + localCcaFitName(metrics_.fit) + ")";
    err.title = "NMSE (test split)";
    err.yLabel = "NMSE";
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const std::string& system : alphaSystemIds()) {
        LineSeries c, e;
        c.name = e.name = systemLabel(system);
        for (const AlphaResult* r : all)
            if (const Table2Row* row = r->score(system, kTest)) {
                c.x.push_back(r->alpha);
                c.y.push_back(row->localCca);
                c.bandLow.push_back(row->low);
                c.bandHigh.push_back(row->high);
                e.x.push_back(r->alpha);
                e.y.push_back(row->nmse);
                lo = std::min(lo, r->alpha);
                hi = std::max(hi, r->alpha);
            }
        if (c.x.empty()) continue;
        if (const SystemInfo* info = findSystem(system)) {
            const Rgb colour{info->rgb[0], info->rgb[1], info->rgb[2]};
            cca.colours[c.name] = err.colours[e.name] = colour;
        }
        cca.series.push_back(c);
        err.series.push_back(e);
    }
    if (std::isfinite(lo)) {
        if (hi <= lo) {
            lo -= 0.5;
            hi += 0.5;
        }
        cca.xMin = err.xMin = lo;
        cca.xMax = err.xMax = hi;
        if (folder_.hasSplit(kTest)) {
            try {
                std::vector<ScoredStretch> scored = stretches(kTest, nullptr);
                if (folder_.hasSplit(kTrain))
                    for (ScoredStretch& piece : stretches(kTrain, nullptr)) scored.push_back(std::move(piece));
                TrainingStretches training;
                const ChanceDistribution d = pooledChance(stretchesOf(scored, {"test", kTest}, "", &training), metrics_);
                LineSeries band;
                band.name = "chance (mean to 95th pct.)";
                band.x = {lo, hi};
                band.y = {d.mean, d.mean};
                band.bandLow = {d.mean, d.mean};
                band.bandHigh = {d.p95, d.p95};
                band.dashed = true;
                band.reference = true;
                cca.colours[band.name] = seriesColour("chance");
                cca.series.push_back(band);
            } catch (const InputError&) {
                // The test split is too short for shifts that avoid the window: no band.
            }
        }
        const double own = experimentAlpha();
        if (own >= lo && own <= hi) {
            cca.verticalMarkers.push_back({own, "experiment's \xCE\xB1"});
            err.verticalMarkers.push_back({own, "experiment's \xCE\xB1"});
        }
    }
    ensureDirectory(into.figuresDir());
    const FigureSize panel{kColumnWidth, 190};
    writeFigure(into.figuresDir() + "/alpha_sweep", sideBySide({drawLineChart(cca, panel), drawLineChart(err, panel)}));
}

}  // namespace headmotion
