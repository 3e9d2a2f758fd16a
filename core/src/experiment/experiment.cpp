// runExperiment: data → models → metrics → files (experiment.h).
#include "headmotion/experiment.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "headmotion/audio.h"
#include "headmotion/cca.h"
#include "headmotion/error.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/kfold.h"
#include "headmotion/seed.h"
#include "headmotion/systems.h"
#include "headmotion/features.h"
#include "headmotion/cca_context.h"
#include "headmotion/lag.h"
#include "headmotion/metrics.h"
#include "headmotion/models.h"
#include "headmotion/motion.h"
#include "headmotion/motion_csv.h"
#include "headmotion/retrain.h"
#include "headmotion/table.h"
#include "headmotion/vad.h"
#include "run_log.h"

namespace headmotion {

namespace fs = std::filesystem;

// ---- parsing ------------------------------------------------------------------------------------

TakeSpec parseTake(const std::string& text) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t colon = text.find(':', start);
        parts.push_back(text.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty())
        throw UsageError("--take " + text + ": expected AUDIO:MOTION or AUDIO:MOTION:SEGMENTS (e.g. a.wav:a.bvh)");
    return {parts[0], parts[1], parts.size() == 3 ? parts[2] : ""};
}

namespace {

std::vector<std::string> splitOn(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

double parseFraction(const std::string& s, const std::string& whole) {
    try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used == s.size() && v >= 0 && v <= 1) return v;
    } catch (const std::exception&) {
    }
    throw UsageError("--split " + whole + ": '" + s + "' is not a fraction in [0, 1]");
}

}  // namespace

SplitSpec parseSplit(const std::string& text) {
    SplitSpec s;
    s.text = text;
    if (text.rfind("time:", 0) == 0) {
        s.kind = SplitSpec::Kind::Time;
        const auto f = splitOn(text.substr(5), ',');
        if (f.size() != 3) throw UsageError("--split " + text + ": expected time:TRAIN,VALID,TEST fractions, e.g. time:0.7,0.15,0.15");
        s.trainFraction = parseFraction(f[0], text);
        s.validFraction = parseFraction(f[1], text);
        s.testFraction = parseFraction(f[2], text);
        if (std::abs(s.trainFraction + s.validFraction + s.testFraction - 1.0) > 1e-6)
            throw UsageError("--split " + text + ": the fractions must add up to 1");
        if (s.trainFraction <= 0 || s.testFraction <= 0) throw UsageError("--split " + text + ": train and test must not be empty");
        return s;
    }
    if (text.rfind("takes:", 0) == 0) {
        s.kind = SplitSpec::Kind::Takes;
        const auto groups = splitOn(text.substr(6), '/');
        if (groups.size() != 3) throw UsageError("--split " + text + ": expected takes:TRAIN/VALID/TEST, e.g. takes:0,1/2/3");
        std::vector<int>* lists[3] = {&s.train, &s.valid, &s.test};
        for (int g = 0; g < 3; ++g) {
            if (groups[std::size_t(g)].empty()) continue;
            for (const auto& item : splitOn(groups[std::size_t(g)], ',')) {
                try {
                    std::size_t used = 0;
                    const long v = std::stol(item, &used);
                    if (used != item.size() || v < 0 || v > 100000) throw std::invalid_argument(item);
                    lists[g]->push_back(int(v));
                } catch (const std::exception&) {
                    throw UsageError("--split " + text + ": '" + item + "' is not a take index");
                }
            }
        }
        if (s.train.empty() || s.test.empty()) throw UsageError("--split " + text + ": train and test need at least one take each");
        return s;
    }
    if (text.rfind("kfold:", 0) == 0) return parseKfoldSplit(text);
    throw UsageError("--split " + text + ": expected takes:TRAIN/VALID/TEST, time:TRAIN,VALID,TEST or kfold:K");
}

void validateSplit(const SplitSpec& split, int takes) {
    if (split.kind != SplitSpec::Kind::Takes) return;
    std::vector<int> seen(std::size_t(std::max(0, takes)), 0);
    for (const auto* list : {&split.train, &split.valid, &split.test})
        for (int i : *list) {
            if (i >= takes)
                throw UsageError("--split " + split.text + ": take " + std::to_string(i) + " does not exist (" + std::to_string(takes) +
                                 " --take given, indices from 0)");
            if (seen[std::size_t(i)]++) throw UsageError("--split " + split.text + ": take " + std::to_string(i) + " is in two splits");
        }
}

// ---- the run ------------------------------------------------------------------------------------

namespace {

struct Piece {
    int take = 0;
    int split = 0;  // 0 train, 1 valid, 2 test
    Eigen::Index start = 0;
    Eigen::MatrixXf waveform, mfcc, fbank, f0e, wAe, wCccae;
    Eigen::MatrixXf motion;  // 3 × n radians
    FrameMask speaking;
    Eigen::Index frames() const { return motion.cols(); }
};

std::string fmt(double v, int digits = 3) {
    if (!std::isfinite(v)) return "nan";
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

std::string duration(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0) return "?";
    const long s = long(seconds + 0.5);
    std::ostringstream o;
    if (s >= 3600) o << s / 3600 << "h";
    if (s >= 60) o << (s / 60) % 60 << "m";
    o << s % 60 << "s";
    return o.str();
}

class Runner {
public:
    explicit Runner(const ExperimentOptions& o) : opt_(o), cfg_(o.config) {}

    ExperimentResults run();

private:
    const ExperimentOptions& opt_;
    ExperimentConfig cfg_;
    std::string tmp_;
    RunLog log_;
    std::vector<Piece> pieces_;
    LagInput trainingLag_;  // the training frames of every take, for the lag analysis
    ExperimentResults res_;
    int stage_ = 0;
    const int stages_ = 11;
    std::string stageName_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();

    void log(const std::string& line) { log_.line(line, opt_.log); }
    void progress(const std::string& line) {
        if (opt_.progress) opt_.progress(line);
    }
    void checkCancel() {
        if (opt_.cancel && opt_.cancel->load()) throw Cancelled("cancelled during " + stageName_);
    }
    void stage(const std::string& name) {
        checkCancel();
        ++stage_;
        stageName_ = name;
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const std::string line = "[" + std::to_string(stage_) + "/" + std::to_string(stages_) + "] " + name + "  (" + duration(t) + " elapsed)";
        log(line);
        progress(line);
    }
    TrainHooks hooks() {
        TrainHooks h;
        h.threads = cfg_.threads;
        h.cancel = opt_.cancel;
        h.onEpoch = [this](const nn::EpochReport& r) {
            std::ostringstream s;
            s << "[" << stage_ << "/" << stages_ << "] " << r.modelName << " epoch " << r.epoch << "/" << r.maxEpochs << " loss "
              << fmt(r.trainLoss, 4);
            if (std::isfinite(r.validLoss)) s << " valid " << fmt(r.validLoss, 4) << (r.improved ? "*" : "");
            for (const auto& [k, v] : r.metrics)
                if (k == "cca" || k == "valid_cca") s << " " << k << " " << fmt(v, 3);
            s << " | " << fmt(r.seconds, 1) << " s/epoch, <= " << duration(r.seconds * (r.maxEpochs - r.epoch)) << " left in this model";
            log(s.str());
            progress(s.str());
        };
        return h;
    }
    void requireNotCancelled(bool cancelled) {
        if (cancelled) throw Cancelled("cancelled during " + stageName_);
    }

    void load();
    // Adds frames [a, b) of a take to the lag analysis's input: only they are used, and takes
    // are kept apart by more than the largest lag.
    void addTrainingLag(const Signal& analysis, const MotionTrack& motion, const FrameMask& speaking, Eigen::Index a, Eigen::Index b) {
        const Eigen::Index n = Eigen::Index(speaking.size());
        FrameMask use(speaking.size(), 0), valid(speaking.size(), 0);
        for (Eigen::Index t = a; t < b && t < n; ++t) use[std::size_t(t)] = speaking[std::size_t(t)], valid[std::size_t(t)] = motion.valid[std::size_t(t)];
        const LagOptions defaults;
        appendLagInput(trainingLag_, lagInput(analysis, motion.rotvec.leftCols(n), valid, use), int(std::lround(defaults.maxLagSeconds * kFrameRate)) + 1);
    }
    std::vector<SequenceView> views(int split, Eigen::MatrixXf Piece::*feature) const {
        std::vector<SequenceView> v;
        for (const auto& p : pieces_)
            if (p.split == split) v.push_back({&(p.*feature), &p.motion, &p.speaking});
        return v;
    }
    // A split's pieces concatenated: matrices side by side, the mask, the time of each frame.
    Eigen::MatrixXd concat(int split, Eigen::MatrixXf Piece::*feature) const {
        Eigen::Index n = 0, d = 0;
        for (const auto& p : pieces_)
            if (p.split == split) {
                n += p.frames();
                d = (p.*feature).rows();
            }
        Eigen::MatrixXd out(d, n);
        Eigen::Index j = 0;
        for (const auto& p : pieces_)
            if (p.split == split) {
                out.middleCols(j, p.frames()) = (p.*feature).leftCols(p.frames()).cast<double>();
                j += p.frames();
            }
        return out;
    }
    // x (a split's concatenation) delayed by `lag` frames within each piece: column t holds the
    // frame t − lag of its piece; frames whose source falls outside the piece, or is not
    // speaking, are dropped from the mask.
    void delayWithinPieces(int split, int lag, Eigen::MatrixXd& x, FrameMask& mask) const {
        const Eigen::MatrixXd source = x;
        const FrameMask speaking = mask;
        Eigen::Index offset = 0;
        for (const auto& p : pieces_) {
            if (p.split != split) continue;
            for (Eigen::Index t = 0; t < p.frames(); ++t) {
                const Eigen::Index from = t - lag;
                const bool inside = from >= 0 && from < p.frames();
                if (inside) x.col(offset + t) = source.col(offset + from);
                mask[std::size_t(offset + t)] = inside && speaking[std::size_t(offset + t)] && speaking[std::size_t(offset + from)];
            }
            offset += p.frames();
        }
    }
    FrameMask concatMask(int split) const {
        FrameMask m;
        for (const auto& p : pieces_)
            if (p.split == split) m.insert(m.end(), p.speaking.begin(), p.speaking.end());
        return m;
    }
    // A split's track as the folder holds it: every piece's rows, take-local times.
    void writeSplitCsv(const std::string& path, int split, const Eigen::MatrixXd& motion) const {
        MotionCsv m;
        m.rotvec = motion;
        m.speaking = concatMask(split);
        m.hasSpeaking = m.hasTake = true;
        for (const auto& p : pieces_)
            if (p.split == split)
                for (Eigen::Index i = 0; i < p.frames(); ++i) {
                    m.time.push_back(double(p.start + i) / kFrameRate);
                    m.take.push_back(p.take);
                }
        writeMotionCsv(path, m);
    }
    ExperimentRecord record() const {
        ExperimentRecord r;
        r.config = cfg_;
        r.commandLine = opt_.commandLine;
        r.split = opt_.split.text;
        for (const auto& t : opt_.takes)
            r.takes.push_back({fs::absolute(t.audio).lexically_normal().string(), fs::absolute(t.motion).lexically_normal().string(),
                               t.segments.empty() ? "" : fs::absolute(t.segments).lexically_normal().string()});
        for (int split = 0; split < kSplitCount; ++split)
            for (const auto& p : pieces_)
                if (p.split == split) r.pieces.push_back({p.split, p.take, p.start, p.frames()});
        return r;
    }
    // The chance distribution of a split (take -1) or of one take in it, computed once; nullptr
    // (and a log line) when the stretch is too short for shifts that avoid the window.
    std::map<std::pair<int, int>, ChanceDistribution> chance_;
    const ChanceDistribution* chance(int split, int take, const Eigen::MatrixXd& truth, const FrameMask& mask) {
        const auto key = std::make_pair(split, take);
        if (auto it = chance_.find(key); it != chance_.end()) return &it->second;
        const std::string what = std::string(splitName(split)) + (take >= 0 ? " take " + std::to_string(take) : "");
        ChanceRow row;
        row.split = splitName(split);
        try {
            const ChanceDistribution d = chanceDistribution(truth, mask, cfg_.metrics);
            row.mean = d.mean;
            row.p95 = d.p95;
            row.shifts = d.shifts;
            row.values = d.values;
            if (take < 0) {
                res_.chance.push_back(row);
                log("chance " + what + ": mean " + fmt(d.mean) + ", 95th percentile " + fmt(d.p95) + " over " + std::to_string(d.values.size()) + " shifts");
            }
            return &chance_.emplace(key, d).first->second;
        } catch (const InputError& e) {
            if (take < 0) {
                row.mean = row.p95 = std::numeric_limits<double>::quiet_NaN();
                res_.chance.push_back(row);
            }
            log("chance distribution for " + what + ": " + e.what());
            return nullptr;
        }
    }
    Table2Row table2Row(const std::string& system, int split, int take, const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                        const FrameMask& mask, const ChanceDistribution* dist) const {
        Table2Row r = headmotion::table2Row(system, splitName(split), take, scorePrediction(pred, truth, mask, cfg_.metrics));
        r.pValue = dist ? pValue(*dist, r.localCca) : std::numeric_limits<double>::quiet_NaN();
        return r;
    }
    bool hasSplit(int split) const {
        for (const auto& p : pieces_)
            if (p.split == split) return true;
        return false;
    }
};

void Runner::load() {
    stage("loading " + std::to_string(opt_.takes.size()) + " take(s)");
    for (std::size_t k = 0; k < opt_.takes.size(); ++k) {
        checkCancel();
        const TakeSpec& spec = opt_.takes[k];
        Signal analysis = loadSpeech(spec.audio).analysis;
        MotionTrack motion = loadMotion(spec.motion, cfg_.motion.joint, cfg_.motion.relativeTo, kFrameRate);
        const Alignment a = alignDurations(analysis.duration(), motion.duration());
        log("take " + std::to_string(k) + ": " + spec.audio + " + " + spec.motion + ": " + describe(a) +
            (a.mismatchReported ? "  (durations differ: the shorter is used)" : ""));
        if (a.mismatchReported && opt_.warning)
            opt_.warning("take " + std::to_string(k) + ": " + describe(a) + "; the shorter is used (" + spec.audio + ", " + spec.motion + ")");
        Eigen::MatrixXf wave = waveformFrames(analysis);
        const Eigen::Index n = std::min<Eigen::Index>(wave.cols(), motion.frames());
        if (n < 2 * cfg_.regression.context + 2)
            failInput(spec.audio, "", "too short for the experiment (" + std::to_string(n) + " frames)");
        FrameMask speaking = spec.segments.empty() ? voiceActivity(analysis, cfg_.vad) : readSegments(spec.segments, int(wave.cols()));
        speaking.resize(std::size_t(n));
        for (Eigen::Index t = 0; t < n; ++t)
            if (!motion.valid[std::size_t(t)]) speaking[std::size_t(t)] = 0;
        progress("[" + std::to_string(stage_) + "/" + std::to_string(stages_) + "] features of take " + std::to_string(k));
        const Eigen::MatrixXf mfcc = mfcc39(analysis), fbank = fbank27(analysis), f0e = f0e6(analysis);
        const Eigen::MatrixXf rot = motion.rotvec.leftCols(n).cast<float>();
        long sp = 0;
        for (uint8_t s : speaking) sp += s;
        log("take " + std::to_string(k) + ": " + std::to_string(n) + " frames (" + fmt(double(n) / kFrameRate, 1) + " s), " +
            fmt(100.0 * double(sp) / double(n), 1) + " % speaking (" + (spec.segments.empty() ? "VAD" : spec.segments) + ")");
        res_.takes.push_back(spec.audio + " : " + spec.motion);

        // Cut into pieces.
        std::vector<std::pair<int, std::pair<Eigen::Index, Eigen::Index>>> cuts;  // split, [a, b)
        if (opt_.split.kind == SplitSpec::Kind::Kfold) {
            for (const FoldCut& c : foldCuts(opt_.split.folds, opt_.split.fold, int(k), int(opt_.takes.size()), n,
                                             2 * Eigen::Index(cfg_.metrics.window), spec.audio))
                cuts.push_back({c.split, {c.start, c.end}});
        } else if (opt_.split.kind == SplitSpec::Kind::Time) {
            const Eigen::Index a = Eigen::Index(std::llround(double(n) * opt_.split.trainFraction));
            const Eigen::Index b = Eigen::Index(std::llround(double(n) * (opt_.split.trainFraction + opt_.split.validFraction)));
            cuts = {{0, {0, a}}, {1, {a, b}}, {2, {b, n}}};
        } else {
            int which = -1;
            for (int s = 0; s < 3; ++s) {
                const auto& list = s == 0 ? opt_.split.train : s == 1 ? opt_.split.valid : opt_.split.test;
                if (std::find(list.begin(), list.end(), int(k)) != list.end()) which = s;
            }
            if (which < 0) {
                log("take " + std::to_string(k) + " is in no split: not used");
                continue;
            }
            cuts = {{which, {0, n}}};
        }
        for (const auto& [split, range] : cuts) {
            const Eigen::Index a = range.first, len = range.second - range.first;
            if (len <= 0) continue;
            Piece p;
            p.take = int(k);
            p.split = split;
            p.start = a;
            p.waveform = wave.middleCols(a, len);
            p.mfcc = mfcc.middleCols(a, len);
            p.fbank = fbank.middleCols(a, len);
            p.f0e = f0e.middleCols(a, len);
            p.motion = rot.middleCols(a, len);
            p.speaking.assign(speaking.begin() + a, speaking.begin() + a + len);
            pieces_.push_back(std::move(p));
            if (split == 0) addTrainingLag(analysis, motion, speaking, a, a + len);
        }
    }
    if (!trainingLag_.features.empty()) {
        LagOptions lag;
        lag.seed = cfg_.seed;  // lag.cpp draws its shifts from seedFor(seed, its tag)
        res_.lag = lagAnalysis(trainingLag_, lag);
        for (const LagCurve& c : res_.lag) log("lag (training split): " + describe(c));
    }
    if (cfg_.cccae.ccaContext == kCcaContextAuto) {
        cfg_.cccae.ccaContext = chooseCcaContext(res_.lag, &res_.ccaContext);
        res_.config.cccae.ccaContext = cfg_.cccae.ccaContext;  // config.json records the number
        log(res_.ccaContext);
    } else if (cfg_.cccae.ccaContext > 0) {
        res_.ccaContext = "cca_context: K = " + std::to_string(cfg_.cccae.ccaContext) + " frames (as given)";
    }
    for (int s = 0; s < 3; ++s) {
        SplitSummary sum;
        sum.split = splitName(s);
        std::ostringstream what;
        for (const auto& p : pieces_)
            if (p.split == s) {
                sum.frames += p.frames();
                for (uint8_t m : p.speaking) sum.speakingFrames += m;
                if (!what.str().empty()) what << "; ";
                what << "take " << p.take << " " << fmt(double(p.start) / kFrameRate, 1) << "–"
                     << fmt(double(p.start + p.frames()) / kFrameRate, 1) << " s";
            }
        sum.seconds = double(sum.frames) / kFrameRate;
        sum.what = what.str();
        res_.splits.push_back(sum);
        log(std::string(splitName(s)) + ": " + fmt(sum.seconds, 1) + " s, " + std::to_string(sum.speakingFrames) + " speaking frames (" +
            sum.what + ")");
    }
    if (res_.splits[0].speakingFrames < 2 * cfg_.cccae.bottleneck + 2)
        failInput(opt_.takes[0].audio, "", "the training split has only " + std::to_string(res_.splits[0].speakingFrames) +
                                                " speaking frames");
    if (res_.splits[2].speakingFrames == 0) failInput(opt_.takes[0].audio, "", "the test split has no speaking frames");
}

ExperimentResults Runner::run() {
    if (opt_.takes.empty()) throw UsageError("experiment: at least one --take is needed");
    validateSplit(opt_.split, int(opt_.takes.size()));
    if (opt_.outDir.empty()) throw UsageError("experiment: --out is needed");
    cfg_.threads = nn::resolveThreads(cfg_.threads);
    cfg_.metrics.seed = cfg_.metrics.seed;  // recorded as used
    validateConfig(cfg_, "config");
    res_.config = cfg_;
    res_.split = opt_.split.text;
    res_.commandLine = opt_.commandLine;

    const fs::path out = fs::absolute(opt_.outDir).lexically_normal();
    StagedFolder staged(opt_.outDir);
    tmp_ = staged.path();
    try {
        log_.open(ExperimentPaths{tmp_}.log());
        log("headmotion experiment, " + std::to_string(cfg_.threads) + " threads, seed " + std::to_string(cfg_.seed) +
            (cfg_.quick ? ", --quick" : ""));
        if (!opt_.commandLine.empty()) log("command: " + opt_.commandLine);
        load();

        // ---- (A) waveform embedding: AE and CCCAE from one pre-trained autoencoder (saved as
        // models/pretrained.hmm: what every alpha of the sweep starts from, retrain.h)
        const TrainHooks h = hooks();
        const auto trainWave = views(0, &Piece::waveform), validWave = views(1, &Piece::waveform);
        stage("pre-training the waveform autoencoder (layer-wise)");
        PretrainedAutoencoder pre = pretrainWaveformAutoencoder(cfg_, trainWave, validWave, h);
        requireNotCancelled(pre.cancelled);
        ModelSet models;
        ExperimentConfig made = cfg_;
        made.threads = 0;  // the models do not depend on it, so their files do not either
        models.configJson = configJson(made);
        models.pretrained = pre.model;
        models.hasPretrained = true;
        std::vector<std::string> training;  // logged as trained, reported in the paper's order
        {
            stage("AE (alpha = 0): fine-tuning");
            WaveformEmbedder m = makeEmbedder(cfg_.cccae, "ae", 0.0, seedFor(cfg_.seed, 3));
            const EmbedderTraining t = trainEmbedder(m, trainWave, validWave, cfg_.cccae, seedFor(cfg_.seed, 13), h, &pre.model);
            requireNotCancelled(t.fineTuning.cancelled);
            training.push_back(trainingLine("ae", t, cfg_.cccae));
            log(training.back());
            models.embedders["ae"] = std::move(m);
        }

        // ---- (C) post-filter (on motion alone; before the CCCAE, whose predictions it filters)
        stage("post-filter: denoising autoencoder on clean training motion");
        {
            models.postfilter = makePostFilter(cfg_.postfilter, seedFor(cfg_.seed, 40));
            const auto tr = views(0, &Piece::motion), va = views(1, &Piece::motion);
            const auto r = trainPostFilter(models.postfilter, tr, va, cfg_.postfilter, seedFor(cfg_.seed, 41), h);
            for (const auto& x : r) requireNotCancelled(x.cancelled);
            models.hasPostfilter = true;
            training.push_back("postfilter: " + std::to_string(r.back().epochs) + " epochs (best " + std::to_string(r.back().bestEpoch) +
                               "), valid reconstruction MSE " + fmt(r.back().bestValidLoss, 4) + " (corruption " +
                               cfg_.postfilter.corruption + ")");
            log(training.back());
        }

        // ---- the CCCAE at alpha and M_CCCAE: the alpha sweep's own function (retrain.h)
        std::vector<AlphaPiece> alphaPieces;
        for (const auto& p : pieces_) alphaPieces.push_back({p.split, {&p.waveform, &p.motion, &p.speaking}});
        AlphaHooks ah;
        ah.threads = cfg_.threads;
        ah.cancel = opt_.cancel;
        ah.onStage = [this](const std::string& name) { stage(name); };
        ah.onEpoch = [&h](const nn::EpochReport& r, const AlphaState&) { h.onEpoch(r); };
        AlphaTraining cccae = trainAlpha(pre.model, cfg_.cccae.alpha, alphaPieces, cfg_, &models.postfilter, ah);
        requireNotCancelled(cccae.cancelled);
        for (const auto& line : cccae.training) log(line);
        training.insert(training.begin() + 1, cccae.training.front());
        models.embedders["cccae"] = cccae.cccae;
        models.regressors["cccae"] = cccae.regressor;
        for (std::size_t i = 0; i < pieces_.size(); ++i) {
            pieces_[i].wAe = models.embedders["ae"].embed(pieces_[i].waveform, cfg_.threads);
            pieces_[i].wCccae = std::move(cccae.features[i]);
        }

        // ---- Table 1
        stage("Table 1: local CCA of each speech feature with the head motion");
        {
            const std::vector<std::pair<std::string, Eigen::MatrixXf Piece::*>> feats = {
                {"f0e", &Piece::f0e}, {"fbank", &Piece::fbank}, {"mfcc", &Piece::mfcc},
                {"waveform", &Piece::waveform}, {"w_ae", &Piece::wAe}, {"w_cccae", &Piece::wCccae}};
            // With a CCA context, every feature also at the coupling lag (Table1Row::lagMs).
            const int coupling = cfg_.cccae.ccaContext > 0 ? couplingLagFrames(res_.lag) : 0;
            std::vector<std::tuple<int, int, int>> jobs;
            for (int s = 0; s < 3; ++s)
                if (hasSplit(s))
                    for (int f = 0; f < int(feats.size()); ++f) {
                        jobs.push_back({f, s, 0});
                        if (coupling != 0) jobs.push_back({f, s, coupling});
                    }
            std::vector<Table1Row> rows(jobs.size());
            std::vector<std::string> errors(jobs.size());
#pragma omp parallel for schedule(dynamic) num_threads(cfg_.threads)
            for (int j = 0; j < int(jobs.size()); ++j) {
                const auto [f, s, lag] = jobs[std::size_t(j)];
                Table1Row& r = rows[std::size_t(j)];
                r.feature = feats[std::size_t(f)].first;
                r.split = splitName(s);
                r.lagMs = int(std::lround(1000.0 * lag / kFrameRate));
                try {
                    Eigen::MatrixXd x = concat(s, feats[std::size_t(f)].second);
                    const Eigen::MatrixXd y = concat(s, &Piece::motion);
                    FrameMask m = concatMask(s);
                    if (lag != 0) delayWithinPieces(s, lag, x, m);
                    const LocalCcaSummary l = localCcaSummary(x, y, m, cfg_.metrics);
                    r.localCca = l.mean;
                    r.low = l.low;
                    r.high = l.high;
                    r.windows = int(l.windowScores.size());
                    try {
                        const ChanceCorrected c = chanceCorrectedLocalCca(x, y, m, cfg_.metrics);
                        r.shiftedMean = c.shiftedMean;
                        r.chanceCorrected = c.corrected;
                    } catch (const InputError& e) {
                        r.shiftedMean = r.chanceCorrected = std::numeric_limits<double>::quiet_NaN();
                        errors[std::size_t(j)] = std::string("table 1, ") + r.feature + "/" + r.split + ": no chance correction: " + e.what();
                    }
                } catch (const std::exception& e) {
                    errors[std::size_t(j)] = std::string("table 1, ") + r.feature + "/" + r.split + ": " + e.what();
                    r.localCca = r.low = r.high = r.shiftedMean = r.chanceCorrected = std::numeric_limits<double>::quiet_NaN();
                }
            }
            for (const auto& e : errors)
                if (!e.empty()) log(e);
            res_.table1 = rows;
            for (const auto& r : rows)
                log("table1 " + r.feature + " " + r.split + (r.lagMs ? " at " + std::to_string(r.lagMs) + " ms" : "") + ": local CCA " + fmt(r.localCca) + " [" + fmt(r.low) + ", " + fmt(r.high) +
                    "], chance-corrected " + fmt(r.chanceCorrected));
        }

        // ---- (B) regression
        struct System {
            std::string name;
            Eigen::MatrixXf Piece::*feature;
        };
        // The registry's regressions, each on its input feature.
        const std::map<std::string, Eigen::MatrixXf Piece::*> featureOf = {{"mfcc", &Piece::mfcc}, {"w_ae", &Piece::wAe}, {"w_cccae", &Piece::wCccae}};
        std::vector<System> systems;
        for (const std::string& id : regressionIds()) systems.push_back({id, featureOf.at(findSystem(id)->feature)});
        int tag = 20;
        for (const auto& sys : systems) {
            if (sys.name == "cccae") continue;  // trained above
            stage(systemLabel(sys.name) + ": regression on ±" + std::to_string(cfg_.regression.context) + " frames");
            const auto tr = views(0, sys.feature), va = views(1, sys.feature);
            ContextRegressor m = makeRegressor(cfg_.regression, sys.name, int(tr.front().features->rows()), seedFor(cfg_.seed, uint64_t(tag)));
            const RegressorTraining t = trainRegressor(m, tr, va, cfg_.regression, seedFor(cfg_.seed, uint64_t(tag) + 1), h,
                                                       "M_" + sys.name, cfg_.metrics);
            requireNotCancelled(t.fineTuning.cancelled);
            training.insert(training.end() - 1, trainingLine("M_" + sys.name, t, cfg_.regression));
            log(*(training.end() - 2));
            models.regressors[sys.name] = std::move(m);
            tag += 2;
        }
        training.insert(training.end() - 1, cccae.training.back());
        res_.training = training;

        // ---- evaluation
        stage("evaluating: NMSE, local CCA, chance distribution, SD");
        const ExperimentPaths files{tmp_};
        const ExperimentRecord rec = record();
        ensureDirectory(files.predictionsDir());
        for (int s = 0; s < kSplitCount; ++s) {
            checkCancel();
            if (!hasSplit(s)) continue;
            const Eigen::MatrixXd truth = concat(s, &Piece::motion);
            const FrameMask mask = concatMask(s);
            writeSplitCsv(files.truth(s), s, truth);
            const ChanceDistribution* dist = chance(s, -1, truth, mask);
            if (s == kTest) {
                const MotionSd g = sd(truth, mask, cfg_.metrics.frameRate);
                for (int a = 0; a < 3; ++a) res_.sd.push_back({"groundtruth", a, g.sd(a), g.sdVelocity(a)});
            }
            // Per-take rows too when the split holds several takes (the pooled row is the take otherwise).
            std::vector<int> takes;
            for (const auto& p : pieces_)
                if (p.split == s && std::find(takes.begin(), takes.end(), p.take) == takes.end()) takes.push_back(p.take);
            if (takes.size() < 2) takes.clear();
            for (const auto& sys : systems)
                for (int pf = 0; pf < 2; ++pf) {
                    const std::string name = systemId(sys.name, pf == 1);
                    Eigen::MatrixXd pred(3, truth.cols());
                    Eigen::Index j = 0;
                    for (std::size_t i = 0; i < pieces_.size(); ++i) {
                        const Piece& p = pieces_[i];
                        if (p.split != s) continue;
                        Eigen::MatrixXf m;
                        if (sys.name == "cccae") {
                            m = pf ? cccae.postfiltered[i] : cccae.predictions[i];
                        } else {
                            m = models.regressors[sys.name].predict(p.*(sys.feature), cfg_.threads);
                            if (pf) m = models.postfilter.apply(m, cfg_.threads);
                        }
                        pred.middleCols(j, p.frames()) = m.cast<double>();
                        j += p.frames();
                    }
                    writeSplitCsv(files.prediction(name, s), s, pred);
                    const Table2Row r = table2Row(name, s, -1, pred, truth, mask, dist);
                    res_.table2.push_back(r);
                    log("table2 " + name + " " + splitName(s) + ": NMSE " + fmt(r.nmse) + ", local CCA " + fmt(r.localCca) + " [" + fmt(r.low) +
                        ", " + fmt(r.high) + "], global CCA " + fmt(r.globalCca) + ", p " + fmt(r.pValue, 4));
                    for (int take : takes) {
                        const std::vector<Eigen::Index> cols = rec.rowsOf(s, take);
                        Eigen::MatrixXd pt(3, Eigen::Index(cols.size())), tt(3, Eigen::Index(cols.size()));
                        FrameMask mt(cols.size());
                        for (std::size_t c = 0; c < cols.size(); ++c) {
                            pt.col(Eigen::Index(c)) = pred.col(cols[c]);
                            tt.col(Eigen::Index(c)) = truth.col(cols[c]);
                            mt[c] = mask[std::size_t(cols[c])];
                        }
                        res_.table2.push_back(table2Row(name, s, take, pt, tt, mt, chance(s, take, tt, mt)));
                    }
                    if (s == kTest) {
                        const MotionSd v = sd(pred, mask, cfg_.metrics.frameRate);
                        for (int a = 0; a < 3; ++a) res_.sd.push_back({name, a, v.sd(a), v.sdVelocity(a)});
                        const LocalCcaSummary l = localCcaSummary(pred, truth, mask, cfg_.metrics);
                        LocalCcaCurve curve;
                        curve.system = name;
                        for (std::size_t w = 0; w < l.windowStarts.size(); ++w) {
                            curve.seconds.push_back((double(l.windowStarts[w]) + 0.5 * cfg_.metrics.window) / cfg_.metrics.frameRate);
                            curve.scores.push_back(l.windowScores[w]);
                        }
                        res_.curves.push_back(curve);
                    }
                }
        }

        // ---- files
        stage("writing tables, figures, report and models");
        saveModels(files.models(), models);
        writeFileAtomically(files.config(), [&](std::ostream& o) { o << recordJson(rec); });
        res_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        writeResultTables(tmp_, res_);
        writeFigures(files.figuresDir(), res_);
        writeReportMarkdown(files.report(), res_);
        checkCancel();
        log("done in " + duration(res_.seconds) + "; results in " + out.string());
        log_.close();
        staged.publish();
    } catch (...) {
        log_.close();
        throw;
    }
    return res_;
}

}  // namespace

ExperimentResults runExperiment(const ExperimentOptions& options) {
    if (options.split.kind == SplitSpec::Kind::Kfold && options.split.fold == 0) return runKfoldExperiment(options);
    Runner r(options);
    return r.run();
}

}  // namespace headmotion
