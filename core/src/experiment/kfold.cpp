// Cross-validation: the fold rule and the pooled run (kfold.h).
#include "headmotion/kfold.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/features.h"
#include "headmotion/models.h"
#include "headmotion/motion.h"
#include "headmotion/motion_csv.h"
#include "headmotion/pooled.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"
#include "run_log.h"

namespace headmotion {

namespace fs = std::filesystem;

// ---- the fold rule ------------------------------------------------------------------------------

SplitSpec parseKfoldSplit(const std::string& text) {
    SplitSpec s;
    s.text = text;
    s.kind = SplitSpec::Kind::Kfold;
    const std::string k = text.substr(6);
    std::size_t used = 0;
    long v = 0;
    try {
        v = std::stol(k, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (k.empty() || used != k.size() || !std::isdigit(static_cast<unsigned char>(k[0])))
        throw UsageError("--split " + text + ": '" + k + "' is not a whole number of folds (e.g. kfold:6)");
    if (v < 2 || v > 1000) throw UsageError("--split " + text + ": the number of folds must be in 2..1000");
    s.folds = int(v);
    return s;
}

std::vector<FoldCut> foldCuts(int folds, int fold, int take, int takes, Eigen::Index n, Eigen::Index minTestFrames,
                              const std::string& name) {
    const std::string split = "kfold:" + std::to_string(folds);
    if (folds < 2) throw UsageError("--split " + split + ": the number of folds must be at least 2");
    if (fold < 1 || fold > folds) throw UsageError("--split " + split + ": fold " + std::to_string(fold) + " is not in 1.." + std::to_string(folds));
    // The test stretch [a, b) of this take in this fold (empty: the whole take trains).
    Eigen::Index a = 0, b = 0;
    if (takes >= folds) {
        if (take % folds == fold - 1) a = 0, b = n;
        if (n < minTestFrames)
            failInput(name, "", split + " tests this take (take " + std::to_string(take) + ", " + std::to_string(n) +
                                    " frames) whole, and it is shorter than two local-CCA windows (" + std::to_string(minTestFrames) +
                                    " frames) that its chance distribution needs: use longer takes, or fewer folds than takes to cut them in time");
    } else {
        a = Eigen::Index(std::llround(double(n) * double(fold - 1) / double(folds)));
        b = Eigen::Index(std::llround(double(n) * double(fold) / double(folds)));
        // The shortest fold decides; rounding makes folds differ by at most a frame.
        const Eigen::Index shortest = n / folds;
        if (shortest < minTestFrames) {
            const long most = long(n / std::max<Eigen::Index>(1, minTestFrames));
            failInput(name, "", split + " cuts take " + std::to_string(take) + " (" + std::to_string(n) + " frames) into folds of " +
                                    std::to_string(shortest) + " frames, fewer than two local-CCA windows (" + std::to_string(minTestFrames) +
                                    " frames) that each fold's chance distribution needs: " +
                                    (most >= 2 ? "at most kfold:" + std::to_string(most) + " here" : "the take is too short for cross-validation"));
        }
    }
    std::vector<FoldCut> out;
    const auto add = [&](int s, Eigen::Index from, Eigen::Index to) {
        if (to > from) out.push_back({s, from, to});
    };
    if (b <= a) {  // a training take: its last 15 % validates
        const Eigen::Index v = Eigen::Index(std::llround(double(n) * kKfoldValidFraction));
        add(kTrain, 0, n - v);
        add(kValid, n - v, n);
        return out;
    }
    const Eigen::Index before = a, after = n - b;
    const Eigen::Index v = Eigen::Index(std::llround(double(before + after) * kKfoldValidFraction));
    if (after > v) {  // validation at the end of the take, apart from the test stretch
        add(kTrain, 0, a);
        add(kTest, a, b);
        add(kTrain, b, n - v);
        add(kValid, n - v, n);
    } else {  // the test stretch reaches (near) the end: validation at the start
        add(kValid, 0, v);
        add(kTrain, v, a);
        add(kTest, a, b);
        add(kTrain, b, n);
    }
    return out;
}

// ---- the pooled run -----------------------------------------------------------------------------

namespace {

std::string fmt(double v, int digits = 3) {
    if (!std::isfinite(v)) return "nan";
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

const char* const kFeatures[] = {"f0e", "fbank", "mfcc", "waveform", "w_ae", "w_cccae"};
constexpr int kFeatureCount = 6;

// One fold's test stretch of one take, with everything the pooled tables need.
struct TestPiece {
    int fold = 0, take = 0;
    Eigen::Index start = 0, frames = 0;
    Eigen::MatrixXd truth;                        // 3 × n
    FrameMask speaking;
    std::map<std::string, Eigen::MatrixXd> pred;  // by system
    Eigen::MatrixXd feature[kFeatureCount];       // kFeatures, d × n
};

// The rows of `m` [row, row + n) as a matrix.
Eigen::MatrixXd rowsOf(const MotionCsv& m, Eigen::Index row, Eigen::Index n) { return m.rotvec.middleCols(row, n); }

class KfoldRun {
public:
    explicit KfoldRun(const ExperimentOptions& o) : opt_(o), K_(o.split.folds) {}
    ExperimentResults run();

private:
    const ExperimentOptions& opt_;
    const int K_;
    std::string tmp_;
    RunLog log_;
    std::vector<TestPiece> pieces_;  // time order: take, then start
    std::vector<std::string> systems_;
    ExperimentResults res_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();

    void log(const std::string& line) { log_.line(line, opt_.log); }
    void progress(const std::string& line) {
        if (opt_.progress) opt_.progress(line);
    }
    void collect(int fold, const ExperimentFolder& f);
    std::vector<Stretch> stretches(int fold, int take, const std::string& system, int feature) const;
    void score();
    void writeFolder();
};

void KfoldRun::collect(int fold, const ExperimentFolder& f) {
    const MotionCsv truth = f.truth(kTest);
    std::map<std::string, MotionCsv> pred;
    for (const std::string& s : f.predictedSystems(kTest)) pred[s] = f.prediction(s, kTest);
    if (systems_.empty())
        for (const auto& s : f.predictedSystems(kTest)) systems_.push_back(s);
    const ModelSet models = loadModels(f.paths.models());
    const int threads = f.config.threads;
    Eigen::Index row = 0;
    std::map<int, SpeechAudio> audio;
    for (const ExperimentPiece& p : f.pieces) {
        if (p.split != kTest) continue;
        TestPiece t;
        t.fold = fold;
        t.take = p.take;
        t.start = p.start;
        t.frames = p.frames;
        t.truth = rowsOf(truth, row, p.frames);
        t.speaking.assign(truth.speaking.begin() + row, truth.speaking.begin() + row + p.frames);
        for (const auto& [s, m] : pred) t.pred[s] = rowsOf(m, row, p.frames);
        // Table 1's features of the stretch, as the fold computed them: from the whole take, and
        // the W features through the fold's own AE and CCCAE.
        if (!audio.count(p.take)) audio.emplace(p.take, loadSpeech(opt_.takes[std::size_t(p.take)].audio));
        const Signal& a = audio.at(p.take).analysis;
        const Eigen::MatrixXf wave = waveformFrames(a);
        const Eigen::MatrixXf mine[4] = {f0e6(a), fbank27(a), mfcc39(a), wave};
        for (int k = 0; k < 4; ++k) t.feature[k] = mine[k].middleCols(p.start, p.frames).cast<double>();
        const Eigen::MatrixXf w = wave.middleCols(p.start, p.frames);
        t.feature[4] = models.embedders.at("ae").embed(w, threads).cast<double>();
        t.feature[5] = models.embedders.at("cccae").embed(w, threads).cast<double>();
        pieces_.push_back(std::move(t));
        row += p.frames;
    }
}

// The stretches of fold `fold` (0: every fold) and take `take` (-1: every take): a system's
// prediction (feature < 0) or a Table-1 feature, against the truth.
std::vector<Stretch> KfoldRun::stretches(int fold, int take, const std::string& system, int feature) const {
    std::vector<Stretch> out;
    for (const TestPiece& p : pieces_)
        if ((fold == 0 || p.fold == fold) && (take < 0 || p.take == take))
            out.push_back({feature < 0 ? (system.empty() ? &p.truth : &p.pred.at(system)) : &p.feature[feature], &p.truth, &p.speaking});
    return out;
}

void KfoldRun::score() {
    const MetricOptions& m = res_.config.metrics;
    std::vector<int> takes;
    for (const TestPiece& p : pieces_)
        if (std::find(takes.begin(), takes.end(), p.take) == takes.end()) takes.push_back(p.take);
    std::sort(takes.begin(), takes.end());
    if (takes.size() < 2) takes.clear();
    // "test" = every fold pooled, then a row per fold; per take only for the pooled row.
    struct Group {
        std::string split;
        int fold, take;
    };
    std::vector<Group> groups = {{"test", 0, -1}};
    for (int take : takes) groups.push_back({"test", 0, take});
    for (int k = 1; k <= K_; ++k) groups.push_back({"fold" + std::to_string(k), k, -1});

    // Chance: one per group, from the truth's shifts within each stretch.
    std::map<std::pair<int, int>, ChanceDistribution> chance;
    for (const Group& g : groups) {
        const ChanceDistribution d = pooledChance(stretches(g.fold, g.take, "", -1), m);
        chance.emplace(std::make_pair(g.fold, g.take), d);
        if (g.take < 0) {
            res_.chance.push_back({g.split, d.mean, d.p95, g.fold == 0 ? std::vector<long>() : d.shifts, d.values});
            if (g.fold == 0)  // the pooled row's shifts differ per stretch: record the draw number
                for (std::size_t i = 0; i < d.values.size(); ++i) res_.chance.back().shifts.push_back(long(i));
            log("chance " + g.split + ": mean " + fmt(d.mean) + ", 95th percentile " + fmt(d.p95) + " over " + std::to_string(d.values.size()) +
                " shifts");
        }
    }
    // Table 1.
    for (const Group& g : groups) {
        if (g.take >= 0) continue;
        for (int f = 0; f < kFeatureCount; ++f) {
            Table1Row r;
            r.feature = kFeatures[f];
            r.split = g.split;
            const auto s = stretches(g.fold, -1, "", f);
            const LocalCcaSummary l = pooledLocalCca(s, m);
            const ChanceCorrected c = pooledChanceCorrected(s, m);
            r.localCca = l.mean;
            r.low = l.low;
            r.high = l.high;
            r.windows = int(l.windowScores.size());
            r.shiftedMean = c.shiftedMean;
            r.chanceCorrected = c.corrected;
            res_.table1.push_back(r);
            log("table1 " + r.feature + " " + r.split + ": local CCA " + fmt(r.localCca) + " [" + fmt(r.low) + ", " + fmt(r.high) +
                "], chance-corrected " + fmt(r.chanceCorrected) + ", " + std::to_string(r.windows) + " windows");
        }
    }
    // Table 2, the SD and the curves of the pooled test split.
    for (const std::string& sys : systems_)
        for (const Group& g : groups) {
            const PredictionScore p = pooledScore(stretches(g.fold, g.take, sys, -1), m);
            Table2Row r = table2Row(sys, g.split, g.take, p);
            r.pValue = pValue(chance.at({g.fold, g.take}), r.localCca);
            res_.table2.push_back(r);
            if (g.take < 0)
                log("table2 " + sys + " " + g.split + ": NMSE " + fmt(r.nmse) + ", local CCA " + fmt(r.localCca) + " [" + fmt(r.low) + ", " +
                    fmt(r.high) + "], global CCA " + fmt(r.globalCca) + ", p " + fmt(r.pValue, 4) + ", " + std::to_string(r.windows) +
                    " windows");
            if (g.split == "test" && g.take < 0) {
                LocalCcaCurve curve;
                curve.system = sys;
                for (std::size_t w = 0; w < p.local.windowStarts.size(); ++w) {
                    curve.seconds.push_back((double(p.local.windowStarts[w]) + 0.5 * m.window) / m.frameRate);
                    curve.scores.push_back(p.local.windowScores[w]);
                }
                res_.curves.push_back(curve);
            }
        }
    // SD over the pooled frames; a masked gap between stretches keeps velocity pairs inside one.
    const auto sdOf = [&](const std::string& sys) {
        Eigen::Index n = 0;
        for (const TestPiece& p : pieces_) n += p.frames + 1;
        Eigen::MatrixXd track = Eigen::MatrixXd::Zero(3, n);
        FrameMask mask(std::size_t(n), 0);
        Eigen::Index j = 0;
        for (const TestPiece& p : pieces_) {
            track.middleCols(j, p.frames) = sys.empty() ? p.truth : p.pred.at(sys);
            std::copy(p.speaking.begin(), p.speaking.end(), mask.begin() + j);
            j += p.frames + 1;
        }
        return sd(track, mask, m.frameRate);
    };
    const MotionSd g = sdOf("");
    for (int a = 0; a < 3; ++a) res_.sd.push_back({"groundtruth", a, g.sd(a), g.sdVelocity(a)});
    for (const std::string& sys : systems_) {
        const MotionSd v = sdOf(sys);
        for (int a = 0; a < 3; ++a) res_.sd.push_back({sys, a, v.sd(a), v.sdVelocity(a)});
    }
}

void KfoldRun::writeFolder() {
    const ExperimentPaths files{tmp_};
    ExperimentRecord rec;
    rec.config = res_.config;
    rec.commandLine = opt_.commandLine;
    rec.split = opt_.split.text;
    for (const auto& t : opt_.takes)
        rec.takes.push_back({fs::absolute(t.audio).lexically_normal().string(), fs::absolute(t.motion).lexically_normal().string(),
                             t.segments.empty() ? "" : fs::absolute(t.segments).lexically_normal().string()});
    for (const TestPiece& p : pieces_) {
        ExperimentPiece e;
        e.split = kTest;
        e.take = p.take;
        e.start = p.start;
        e.frames = p.frames;
        e.fold = p.fold;
        rec.pieces.push_back(e);
    }
    ensureDirectory(files.predictionsDir());
    const auto track = [&](const std::string& sys) {
        MotionCsv c;
        Eigen::Index n = 0;
        for (const TestPiece& p : pieces_) n += p.frames;
        c.rotvec.resize(3, n);
        c.hasSpeaking = c.hasTake = true;
        Eigen::Index j = 0;
        for (const TestPiece& p : pieces_) {
            c.rotvec.middleCols(j, p.frames) = sys.empty() ? p.truth : p.pred.at(sys);
            c.speaking.insert(c.speaking.end(), p.speaking.begin(), p.speaking.end());
            for (Eigen::Index i = 0; i < p.frames; ++i) {
                c.time.push_back(double(p.start + i) / kFrameRate);
                c.take.push_back(p.take);
            }
            j += p.frames;
        }
        return c;
    };
    writeMotionCsv(files.truth(kTest), track(""));
    for (const std::string& sys : systems_) writeMotionCsv(files.prediction(sys, kTest), track(sys));
    writeFileAtomically(files.config(), [&](std::ostream& o) { o << recordJson(rec); });
    res_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    writeResultTables(tmp_, res_);
    writeFigures(files.figuresDir(), res_);
    writeReportMarkdown(files.report(), res_);
}

ExperimentResults KfoldRun::run() {
    if (opt_.takes.empty()) throw UsageError("experiment: at least one --take is needed");
    if (opt_.outDir.empty()) throw UsageError("experiment: --out is needed");
    if (K_ < 2) throw UsageError("--split " + opt_.split.text + ": the number of folds must be at least 2");
    const fs::path out = fs::absolute(opt_.outDir).lexically_normal();
    StagedFolder staged(opt_.outDir);
    tmp_ = staged.path();
    try {
        log_.open(ExperimentPaths{tmp_}.log());
        log("headmotion experiment, cross-validation " + opt_.split.text + ": " + std::to_string(K_) +
            " folds, each an experiment of its own in folds/fold<k>");
        if (!opt_.commandLine.empty()) log("command: " + opt_.commandLine);
        for (int k = 1; k <= K_; ++k) {
            const std::string tag = "fold " + std::to_string(k) + "/" + std::to_string(K_) + ": ";
            ExperimentOptions o = opt_;
            o.split.fold = k;
            o.split.text = opt_.split.text + " (fold " + std::to_string(k) + ")";
            o.outDir = foldFolder(tmp_, k);
            o.commandLine = opt_.commandLine.empty() ? "" : opt_.commandLine + "  (fold " + std::to_string(k) + " of " + std::to_string(K_) + ")";
            o.progress = [this, tag](const std::string& line) { progress(tag + line); };
            o.log = [this, tag](const std::string& line) { log(tag + line); };
            if (k > 1) o.warning = nullptr;  // the same takes: warned once
            const ExperimentResults r = runExperiment(o);
            if (k == 1) {
                res_.config = r.config;
                res_.takes = r.takes;
                res_.lag = r.lag;  // fold 1's training split (the report says so)
            }
            for (const SplitSummary& s : r.splits) {
                SplitSummary x = s;
                x.split = "fold" + std::to_string(k) + " " + s.split;
                res_.splits.push_back(x);
            }
            for (const std::string& line : r.training) res_.training.push_back("fold " + std::to_string(k) + ": " + line);
            const std::string line = tag + "done; its folder is folds/fold" + std::to_string(k);
            log(line);
            progress(line);
            collect(k, openExperimentFolder(foldFolder(tmp_, k)));
        }
        std::stable_sort(pieces_.begin(), pieces_.end(),
                         [](const TestPiece& a, const TestPiece& b) { return a.take != b.take ? a.take < b.take : a.start < b.start; });
        res_.split = opt_.split.text;
        res_.commandLine = opt_.commandLine;
        {
            SplitSummary t;
            t.split = "test";
            std::ostringstream what;
            for (const TestPiece& p : pieces_) {
                t.frames += p.frames;
                for (uint8_t s : p.speaking) t.speakingFrames += s;
                what << (what.str().empty() ? "" : "; ") << "fold " << p.fold << ": take " << p.take << " " << fmt(double(p.start) / kFrameRate, 1)
                     << "–" << fmt(double(p.start + p.frames) / kFrameRate, 1) << " s";
            }
            t.seconds = double(t.frames) / kFrameRate;
            t.what = what.str();
            res_.splits.insert(res_.splits.begin(), t);
        }
        progress("pooling the " + std::to_string(K_) + " folds' test stretches: Table 1, Table 2, chance, SD");
        if (opt_.cancel && opt_.cancel->load()) throw Cancelled("cancelled while pooling the folds");
        score();
        writeFolder();
        if (opt_.cancel && opt_.cancel->load()) throw Cancelled("cancelled while writing the pooled results");
        log("done in " + fmt(res_.seconds, 0) + " s; results in " + out.string());
        log_.close();
        staged.publish();
    } catch (...) {
        log_.close();
        throw;
    }
    return res_;
}

}  // namespace

ExperimentResults runKfoldExperiment(const ExperimentOptions& options) {
    KfoldRun r(options);
    return r.run();
}

}  // namespace headmotion
