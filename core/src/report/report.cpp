// Result tables (CSV), figures (PNG via plot.h) and report.md (report.h).
#include "headmotion/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "headmotion/metrics.h"
#include "headmotion/plot.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion {

Table2Row table2Row(const std::string& system, const std::string& split, int take, const PredictionScore& score) {
    Table2Row r;
    r.system = system;
    r.split = split;
    r.take = take;
    r.nmse = score.nmse;
    r.localCca = score.localCca;
    r.low = score.low;
    r.high = score.high;
    r.windows = score.windows;
    r.globalCca = score.globalCca;
    r.pValue = std::numeric_limits<double>::quiet_NaN();
    return r;
}

namespace {

// Fixed notation so the same numbers always give the same bytes.
std::string num(double v, int digits = 6) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    std::string s = buf;
    if (s == "-0.000000" || s == "-0.000" || s == "-0.00") s = s.substr(1);
    return s;
}

const char* kAxes[3] = {"rx", "ry", "rz"};

std::string featureLabel(const std::string& f) {
    static const std::map<std::string, std::string> names = {{"f0e", "F0+Energy"}, {"fbank", "FBank"}, {"mfcc", "MFCC"},
                                                             {"waveform", "waveform"}, {"w_ae", "W_AE"}, {"w_cccae", "W_CCCAE"}};
    auto it = names.find(f);
    return it == names.end() ? f : it->second;
}

const Table1Row* find1(const ExperimentResults& r, const std::string& feature, const std::string& split) {
    for (const auto& x : r.table1)
        if (x.feature == feature && x.split == split && x.lagMs == 0) return &x;
    return nullptr;
}
const Table2Row* find2(const ExperimentResults& r, const std::string& system, const std::string& split) {
    for (const auto& x : r.table2)
        if (x.system == system && x.split == split && x.take < 0) return &x;
    return nullptr;
}
const ChanceRow* findChance(const ExperimentResults& r, const std::string& split) {
    for (const auto& x : r.chance)
        if (x.split == split) return &x;
    return nullptr;
}

std::vector<std::string> systemsOf(const ExperimentResults& r) {
    std::vector<std::string> s;
    for (const auto& x : r.table2)
        if (std::find(s.begin(), s.end(), x.system) == s.end()) s.push_back(x.system);
    return s;
}

}  // namespace

void writeResultTables(const std::string& dir, const ExperimentResults& r) {
    if (!r.table1.empty() || r.table2.empty()) writeFileAtomically(dir + "/table1.csv", [&](std::ostream& o) {
        o << "feature,split,local_cca,chance_corrected,ci_low,ci_high,shifted_mean,windows,lag_ms\n";
        for (const auto& x : r.table1)
            o << x.feature << "," << x.split << "," << num(x.localCca) << "," << num(x.chanceCorrected) << "," << num(x.low) << ","
              << num(x.high) << "," << num(x.shiftedMean) << "," << x.windows << "," << x.lagMs << "\n";
    });
    writeFileAtomically(dir + "/table2.csv", [&](std::ostream& o) {
        // 12 decimals: the viewer and the alpha sweep recompute these to 1e-9 (scorePrediction).
        o << "system,split,take,nmse,local_cca,global_cca,ci_low,ci_high,p_value,windows\n";
        for (const auto& x : r.table2)
            o << x.system << "," << x.split << "," << (x.take >= 0 ? std::to_string(x.take) : "") << "," << num(x.nmse, 12) << ","
              << num(x.localCca, 12) << "," << num(x.globalCca, 12) << "," << num(x.low, 12) << "," << num(x.high, 12) << ","
              << num(x.pValue, 12) << "," << x.windows << "\n";
    });
    if (!r.fits.empty())
        writeFileAtomically(dir + "/local_cca_fits.csv", [&](std::ostream& o) {
            o << "fit,system,split,local_cca,ci_low,ci_high,chance_mean,chance_p95,p_value,windows\n";
            for (const auto& x : r.fits)
                o << x.fit << "," << x.system << "," << x.split << "," << num(x.localCca, 12) << "," << num(x.low, 12) << ","
                  << num(x.high, 12) << "," << num(x.chanceMean, 12) << "," << num(x.chanceP95, 12) << "," << num(x.pValue, 12) << ","
                  << x.windows << "\n";
        });
    writeFileAtomically(dir + "/sd.csv", [&](std::ostream& o) {
        o << "system,axis,sd,sd_velocity\n";
        for (const auto& x : r.sd) o << x.system << "," << kAxes[x.axis] << "," << num(x.sd) << "," << num(x.sdVelocity) << "\n";
    });
    if (!r.lag.empty()) writeLagCsv(dir + "/lag.csv", r.lag);
    writeFileAtomically(dir + "/chance.csv", [&](std::ostream& o) {
        o << "split,shift,local_cca\n";
        for (const auto& c : r.chance)
            for (std::size_t i = 0; i < c.values.size(); ++i) o << c.split << "," << c.shifts[i] << "," << num(c.values[i]) << "\n";
    });
}

namespace {

std::string paperName(const std::string& id) { return id == "chance" ? "chance" : systemLabel(id); }

std::string windowsText(const MetricOptions& m) {
    const double rate = m.frameRate;
    char buf[160];
    std::snprintf(buf, sizeof buf, "windows of %d frames (%.3g s) every %d frames (%.3g s)", m.window, m.window / rate, m.hop,
                  m.hop / rate);
    return buf;
}

}  // namespace

std::vector<ReportFigure> reportFigures(const ExperimentResults& r) {
    std::vector<ReportFigure> out;
    const std::string fit = localCcaFitName(r.config.metrics.fit);
    const FigureSize panel{kColumnWidth, kDefaultHeight};
    // Figure 2: SD of each axis and of its velocity, per system (test split).
    {
        std::vector<std::string> series;
        for (const auto& x : r.sd)
            if (std::find(series.begin(), series.end(), x.system) == series.end()) series.push_back(x.system);
        BarChart pos, vel;
        pos.title = "SD of rotation";
        pos.yLabel = "SD (rad)";
        vel.title = "SD of velocity";
        vel.yLabel = "SD (rad/s)";
        pos.xLabel = vel.xLabel = "rotation axis";
        pos.groups = vel.groups = {"rx", "ry", "rz"};
        for (const auto& s : series) {
            std::vector<double> a(3, std::nan("")), b(3, std::nan(""));
            for (const auto& x : r.sd)
                if (x.system == s) {
                    a[std::size_t(x.axis)] = x.sd;
                    b[std::size_t(x.axis)] = x.sdVelocity;
                }
            pos.series.push_back(paperName(s));
            vel.series.push_back(paperName(s));
            pos.values.push_back(a);
            vel.values.push_back(b);
        }
        bool any = false;
        for (const auto& row : pos.values) any = any || std::any_of(row.begin(), row.end(), [](double v) { return std::isfinite(v); });
        if (any)
            out.push_back({"sd", sideBySide({drawBarChart(pos, panel), drawBarChart(vel, panel)}),
                           "Figure 2: standard deviation of the head's rotation (left) and of its velocity (right) per axis, for "
                           "the ground truth and each system, over the test split's speaking frames."});
    }
    // Local CCA over time on the test split, with the chance mean and 95th percentile.
    if (!r.curves.empty()) {
        LineChart c;
        c.xLabel = "time from the start of the test split (s)";
        c.yLabel = "local CCA (" + fit + ")";
        c.yMin = 0;  // the per-window fit is >= 0; the signed ones go down to their lowest window
        c.yMax = 1;
        std::size_t windows = 0;
        for (const auto& curve : r.curves)
            for (double v : curve.scores)
                if (std::isfinite(v) && v < c.yMin) c.yMin = std::floor(v * 10) / 10;
        for (const auto& curve : r.curves) {
            LineSeries s;
            s.name = paperName(curve.system);
            s.x = curve.seconds;
            s.y = curve.scores;
            const SystemInfo* info = findSystem(curve.system);
            s.dashed = info && info->postfiltered;
            windows = std::max(windows, s.x.size());
            if (std::any_of(s.y.begin(), s.y.end(), [](double v) { return std::isfinite(v); })) c.series.push_back(s);
        }
        if (const ChanceRow* ch = findChance(r, "test"); ch && std::isfinite(ch->mean)) {
            c.horizontalLines.push_back({ch->mean, "chance mean"});
            c.horizontalLines.push_back({ch->p95, "chance 95th percentile", {110, 110, 110}, true});
        }
        if (!c.series.empty())
            out.push_back({"local_cca_test", drawLineChart(c, {kColumnWidth, 200}),
                           "Local CCA (" + fit + ") of each system's predicted rotation with the ground truth per window over "
                           "the test split's speaking frames (" + windowsText(r.config.metrics) + ", " + std::to_string(windows) +
                           " windows; a point per window, at its centre), with the chance mean and 95th percentile of the "
                           "ground truth against its own circular shifts."});
    }
    // Table 1 as bars: raw and chance-corrected local CCA on the test split.
    {
        BarChart b;
        b.yLabel = "local CCA (" + fit + ")";
        b.xLabel = "speech feature";
        b.series = {"raw", "chance-corrected"};
        b.colours = {{"raw", {90, 90, 200}}, {"chance-corrected", {40, 160, 70}}};
        std::vector<double> raw, corr, lo, hi, lo2, hi2;
        for (const auto& x : r.table1)
            if (x.split == "test" && x.lagMs == 0) {
                b.groups.push_back(featureLabel(x.feature));
                raw.push_back(x.localCca);
                corr.push_back(x.chanceCorrected);
                lo.push_back(x.low);
                hi.push_back(x.high);
                lo2.push_back(x.chanceCorrected - (x.localCca - x.low));
                hi2.push_back(x.chanceCorrected + (x.high - x.localCca));
            }
        b.values = {raw, corr};
        b.errorLow = {lo, lo2};
        b.errorHigh = {hi, hi2};
        double lowest = 0;
        for (double v : lo2)
            if (std::isfinite(v)) lowest = std::min(lowest, v);
        b.yMin = lowest < 0 ? lowest - 0.05 : 0;
        bool any = false;
        for (double v : raw) any = any || std::isfinite(v);
        if (any)
            out.push_back({"table1_test", drawBarChart(b, {kColumnWidth, 200}),
                           "Table 1: local CCA (" + fit + ") of each speech feature with the head's rotation over the test split's "
                           "speaking frames, raw and corrected for chance, with 95 % bootstrap intervals (" +
                               windowsText(r.config.metrics) + ")."});
    }
    // Table 2 local CCA per system with intervals, against chance (test).
    {
        BarChart b;
        b.yLabel = "local CCA (" + fit + ")";
        b.groups = {"test split"};
        for (const auto& s : systemsOf(r))
            if (const Table2Row* x = find2(r, s, "test"); x && std::isfinite(x->localCca)) {
                b.series.push_back(paperName(s));
                b.values.push_back({x->localCca});
                b.errorLow.push_back({x->low});
                b.errorHigh.push_back({x->high});
            }
        if (const ChanceRow* ch = findChance(r, "test"); ch && std::isfinite(ch->mean)) {
            b.series.push_back("chance");
            b.values.push_back({ch->mean});
            b.errorLow.push_back({ch->mean});
            b.errorHigh.push_back({ch->p95});
        }
        b.yMin = 0;
        for (const auto& low : b.errorLow)
            for (double v : low)
                if (std::isfinite(v) && v < b.yMin) b.yMin = std::floor(v * 10) / 10;
        b.yMax = 1;
        if (!b.series.empty())
            out.push_back({"table2_test", drawBarChart(b, {kColumnWidth, 200}),
                           "Table 2: local CCA (" + fit + ") of each system's predicted rotation with the ground truth over the "
                           "test split's speaking frames with 95 % bootstrap intervals (" + windowsText(r.config.metrics) +
                               "); chance: the mean of the ground truth against its own circular shifts, its bar up to the 95th "
                               "percentile."});
    }
    if (!r.lag.empty()) out.push_back(lagFigure(r.lag));
    return out;
}

void writeFigures(const std::string& dir, const ExperimentResults& r) {
    ensureDirectory(dir);
    for (const ReportFigure& f : reportFigures(r)) writeFigure(dir + "/" + f.name, f.figure);
}

namespace {
// The figure's markdown under figures/, or nothing when the results have no such figure.
using Figures = std::vector<ReportFigure>;
std::string embedFigure(const Figures& figures, const std::string& name) {
    for (const ReportFigure& f : figures)
        if (f.name == name) return figureMarkdown(f, "figures");
    return "";
}
}  // namespace

std::string figureMarkdown(const ReportFigure& f, const std::string& folder) {
    const std::string stem = (folder.empty() ? "" : folder + "/") + f.name;
    return "![" + f.name + "](" + stem + ".png)\n\n" + f.caption + " ([PDF](" + stem + ".pdf), [SVG](" + stem + ".svg))\n\n";
}

namespace {

bool hasFolds(const ExperimentResults& r) {
    for (const auto& x : r.table2)
        if (x.split.rfind("fold", 0) == 0) return true;
    return false;
}

// The header, the data and the metric definitions.
void reportIntro(std::ostream& o, const ExperimentResults& r) {
    const auto& m = r.config.metrics;
    o << "# headmotion experiment report\n\n";
    if (!r.commandLine.empty()) o << "Command: `" << r.commandLine << "`\n\n";
    o << "Wall time " << num(r.seconds, 1) << " s, " << r.config.threads << " threads, seed " << r.config.seed
      << (r.config.quick ? ", **--quick** (few epochs: a smoke test, not a result)" : "") << ".\n\n";
    o << "## Data\n\n";
    for (std::size_t i = 0; i < r.takes.size(); ++i) o << "- take " << i << ": `" << r.takes[i] << "`\n";
    o << "\nSplit `" << r.split << "`:\n\n| split | seconds | frames | speaking frames | pieces |\n|---|---|---|---|---|\n";
    for (const auto& s : r.splits)
        o << "| " << s.split << " | " << num(s.seconds, 1) << " | " << s.frames << " | " << s.speakingFrames << " | " << s.what << " |\n";
    o << "\nTraining and objective evaluation use only the speaking frames (the paper's protocol).\n\n";

    o << "## Metrics (exact definitions)\n\n" << describeOptions(m) << "\n\n";
    o << "- **NMSE**: per axis, mean squared error over the evaluated (speaking) frames divided by the ground truth's "
         "variance over the same frames; the mean over rx, ry, rz. Predicting the constant mean scores 1.\n"
         "- **Local CCA**: the first canonical correlation (" << m.components << " component(s) averaged) inside windows of "
      << m.window << " frames every " << m.hop << " frames, non-speaking frames dropped inside each window, averaged over "
         "windows; regularisation " << m.reg << " (relative ridge). **[low, high]** is a 95 % percentile bootstrap "
         "interval over windows (" << m.bootstrap << " resamples).\n"
         "- **Global CCA**: the first canonical correlation over all evaluated frames of the split.\n"
         "- **Chance**: local CCA between the ground truth and " << m.shifts << " circular shifts of itself by at least "
         "one window (no window meets its own time), scored on the same frames; mean and 95th percentile. "
         "**p** = (1 + #{chance ≥ score}) / (1 + #shifts): the smallest possible value is 1/" << (m.shifts + 1) << ".\n"
         "- **Chance-corrected** (Table 1): local CCA(feature, motion) minus the mean local CCA(feature, shifted motion). "
         "Per-window CCA of a d-dimensional feature against 3-d motion grows with d without any relation (300 frames "
         "and 100 dimensions give about 0.7 for pure noise), so the raw column ranks features by dimension; the "
         "corrected one does not.\n"
         "- **SD** (Figure 2): population SD of each axis over the test split's speaking frames (rad) and of its "
         "velocity, the frame-to-frame difference × " << m.frameRate << " (rad/s), over consecutive speaking pairs.\n\n";

}

void reportTable1(std::ostream& o, const ExperimentResults& r, const Figures& figs) {
    // Table 1
    o << "## Table 1: local CCA between speech features and head motion\n\n"
         "Paper (Subjects A / B, test; W features also train/valid) beside ours (raw [95 % CI], and chance-corrected), "
         "ours with local CCA fitted '" << localCcaFitName(r.config.metrics.fit) << "' (" << localCcaFitMeaning(r.config.metrics.fit)
      << "; the paper's own definition is not stated beyond \"local CCA\").\n\n"
         "| feature | paper A test | paper B test | ours train | ours valid | ours test | ours test, chance-corrected |\n"
         "|---|---|---|---|---|---|---|\n";
    const std::map<std::string, std::pair<std::string, std::string>> paper1 = {
        {"f0e", {"0.107", "0.117"}},   {"fbank", {"0.143", "0.157"}},
        {"mfcc", {"0.238", "0.257"}},  {"waveform", {"0.186", "0.157"}},
        {"w_ae", {"0.221 / 0.196 / 0.196", "0.110 / 0.135 / 0.176"}},
        {"w_cccae", {"0.264 / 0.234 / 0.248", "0.220 / 0.240 / 0.266"}}};
    for (const std::string f : kTable1Features) {
        const auto p = paper1.at(f);
        o << "| " << featureLabel(f) << " | " << p.first << " | " << p.second;
        for (const std::string s : {"train", "valid", "test"}) {
            const Table1Row* x = find1(r, f, s);
            o << " | " << (x ? num(x->localCca, 3) + " [" + num(x->low, 3) + ", " + num(x->high, 3) + "]" : "–");
        }
        const Table1Row* t = find1(r, f, "test");
        o << " | " << (t ? num(t->chanceCorrected, 3) : "–") << " |\n";
    }
    o << "\n(Paper W rows: train / valid / test.)\n\n" << embedFigure(figs, "table1_test");
    bool lagged = false;
    for (const auto& x : r.table1)
        if (x.lagMs != 0 && x.split == "test") {
            if (!lagged)
                o << "At the training split's coupling lag (the CCCAE has a CCA context): each feature at t − lag against the motion "
                     "at t, test split.\n\n| feature | lag (ms) | local CCA | chance-corrected |\n|---|---|---|---|\n";
            lagged = true;
            o << "| " << featureLabel(x.feature) << " | " << x.lagMs << " | " << num(x.localCca, 3) << " [" << num(x.low, 3) << ", "
              << num(x.high, 3) << "] | " << num(x.chanceCorrected, 3) << " |\n";
        }
    if (lagged) o << "\n";

}

// The three local-CCA definitions side by side on the test split, each with its own chance.
void reportFits(std::ostream& o, const ExperimentResults& r) {
    bool any = false;
    for (const auto& x : r.fits) any |= x.split == "test";
    if (!any) return;
    o << "### Local CCA under each definition (test split)\n\n"
         "The same predictions scored three ways (docs/pipeline.md, \"Local CCA: three definitions\"): `window` refits a CCA "
         "in every 300-frame window (always ≥ 0, and high by chance on smooth motion); `sequence` fits the canonical pair "
         "once on the scored stretch and averages the signed r of the projections per window; `train` fits it on the "
         "training split and applies it unchanged (out of sample). Each has its own chance (the same circular shifts) and "
         "p-value; the configured one (`" << localCcaFitName(r.config.metrics.fit) << "`) is Table 2's.\n\n| system";
    for (LocalCcaFit f : kLocalCcaFits) o << " | " << localCcaFitName(f) << " [CI] | p";
    o << " |\n|---";
    for (std::size_t i = 0; i < std::size(kLocalCcaFits); ++i) o << "|---|---";
    o << "|\n";
    auto row = [&](const std::string& fit, const std::string& system) -> const FitRow* {
        for (const auto& x : r.fits)
            if (x.fit == fit && x.system == system && x.split == "test") return &x;
        return nullptr;
    };
    for (const auto& s : systemsOf(r)) {
        o << "| " << systemLabel(s);
        for (LocalCcaFit f : kLocalCcaFits) {
            const FitRow* x = row(localCcaFitName(f), s);
            o << " | " << (x ? num(x->localCca, 3) + " [" + num(x->low, 3) + ", " + num(x->high, 3) + "]" : "–") << " | "
              << (x ? num(x->pValue, 3) : "–");
        }
        o << " |\n";
    }
    o << "| chance mean / p95";
    for (LocalCcaFit f : kLocalCcaFits) {
        const FitRow* x = nullptr;
        for (const auto& y : r.fits)
            if (!x && y.fit == localCcaFitName(f) && y.split == "test") x = &y;
        o << " | " << (x ? num(x->chanceMean, 3) + " / " + num(x->chanceP95, 3) : "–") << " | ";
    }
    o << " |\n\n";
}

void reportTable2(std::ostream& o, const ExperimentResults& r, const Figures& figs) {
    // Table 2
    o << "## Table 2: predicted head motion against the ground truth\n\n"
         "Our local CCA fitted '" << localCcaFitName(r.config.metrics.fit) << "' (" << localCcaFitMeaning(r.config.metrics.fit)
      << "); the paper's columns are its own numbers. The other definitions are below the chance table.\n\n"
         "| system | paper A train NMSE / CCA | paper A test NMSE / CCA | paper B test NMSE / CCA | ours train NMSE | ours train "
         "local CCA [CI] | ours test NMSE | ours test local CCA [CI] | ours test global CCA | p (test) |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
    const std::map<std::string, std::vector<std::string>> paper2 = {
        {"mfcc", {"0.82 / 0.47", "1.58 / 0.33", "1.71 / 0.34"}},
        {"ae", {"1.01 / 0.18", "1.07 / 0.20", "1.16 / 0.08"}},
        {"cccae", {"0.58 / 0.42", "1.52 / 0.29", "1.33 / 0.24"}}};
    for (const auto& s : systemsOf(r)) {
        auto p = paper2.find(s);
        o << "| " << systemLabel(s);
        for (int i = 0; i < 3; ++i) o << " | " << (p != paper2.end() ? p->second[std::size_t(i)] : "–");
        const Table2Row* tr = find2(r, s, "train");
        const Table2Row* te = find2(r, s, "test");
        auto ci = [](const Table2Row* x) {
            return x ? num(x->localCca, 3) + " [" + num(x->low, 3) + ", " + num(x->high, 3) + "]" : std::string("–");
        };
        o << " | " << (tr ? num(tr->nmse, 3) : "–") << " | " << ci(tr) << " | " << (te ? num(te->nmse, 3) : "–") << " | " << ci(te)
          << " | " << (te ? num(te->globalCca, 3) : "–") << " | " << (te ? num(te->pValue, 3) : "–") << " |\n";
    }
    // Per take, where a split holds several.
    bool perTake = false;
    for (const auto& x : r.table2) perTake |= x.take >= 0;
    if (perTake) {
        o << "\nThe pooled rows of a split of several takes lay their local-CCA windows inside each take's piece and pool "
             "them window by window, since a window across the end of one take and the start of the next would pair two "
             "unrelated motions.\n\nPer take (the split's takes scored on their own frames; `take` as in config.json):\n\n"
             "| system | split | take | NMSE | local CCA [CI] | windows | p |\n|---|---|---|---|---|---|---|\n";
        for (const auto& x : r.table2)
            if (x.take >= 0)
                o << "| " << systemLabel(x.system) << " | " << x.split << " | " << x.take << " | " << num(x.nmse, 3) << " | " << num(x.localCca, 3)
                  << " [" << num(x.low, 3) << ", " << num(x.high, 3) << "] | " << x.windows << " | " << num(x.pValue, 3) << " |\n";
    }
    // Cross-validation (experiment.h): each fold's own rows; the rows above pool them.
    const bool perFold = hasFolds(r);
    if (perFold) {
        long pooled = 0;
        for (const auto& x : r.table2)
            if (x.split == "test" && x.take < 0) pooled = std::max(pooled, long(x.windows));
        o << "\nCross-validation `" << r.split << "`: the `test` numbers above pool every fold's test stretch (" << pooled
          << " local-CCA windows, none across a fold boundary; the bootstrap interval over them, the chance distribution "
             "from circular shifts within each fold pooled the same way). Each fold, tested by the models trained on the "
             "others (its own experiment in `folds/fold<k>/`):\n\n"
             "| system | fold | NMSE | local CCA [CI] | global CCA | windows | p |\n|---|---|---|---|---|---|---|\n";
        for (const auto& x : r.table2)
            if (x.split.rfind("fold", 0) == 0)
                o << "| " << systemLabel(x.system) << " | " << x.split << " | " << num(x.nmse, 3) << " | " << num(x.localCca, 3) << " ["
                  << num(x.low, 3) << ", " << num(x.high, 3) << "] | " << num(x.globalCca, 3) << " | " << x.windows << " | "
                  << num(x.pValue, 3) << " |\n";
        o << "\nTable 1 per fold:\n\n| feature | fold | local CCA [CI] | chance-corrected | windows |\n|---|---|---|---|---|\n";
        for (const auto& x : r.table1)
            if (x.split.rfind("fold", 0) == 0)
                o << "| " << featureLabel(x.feature) << " | " << x.split << " | " << num(x.localCca, 3) << " [" << num(x.low, 3) << ", "
                  << num(x.high, 3) << "] | " << num(x.chanceCorrected, 3) << " | " << x.windows << " |\n";
    }
    o << "\nChance (local CCA of the ground truth with its own circular shifts): paper ρA = 0.16, ρB = 0.11 "
         "(another speaker's motion). Ours:\n\n| split | mean | 95th percentile | shifts |\n|---|---|---|---|\n";
    for (const auto& c : r.chance)
        o << "| " << c.split << " | " << num(c.mean, 3) << " | " << num(c.p95, 3) << " | " << c.values.size() << " |\n";
    o << "\nA system is distinguishable from unsynchronised motion only when its score is above the 95th percentile "
         "(p < 0.05).\n\n" << embedFigure(figs, "table2_test");
    reportFits(o, r);

}

// Figure 2, the curves, the lag analysis and the training lines.
void reportFiguresAndTraining(std::ostream& o, const ExperimentResults& r, const Figures& figs) {
    const bool perFold = hasFolds(r);
    // SD
    o << "## Figure 2: SD of rotation and velocity (test split)\n\n" << embedFigure(figs, "sd")
      << "| system | axis | SD (rad) | SD velocity (rad/s) |\n|---|---|---|---|\n";
    for (const auto& x : r.sd)
        o << "| " << (x.system == "groundtruth" ? "ground truth" : systemLabel(x.system)) << " | " << kAxes[x.axis] << " | "
          << num(x.sd, 4) << " | " << num(x.sdVelocity, 4) << " |\n";
    o << "\n## Local CCA over time (test split)\n\n" << embedFigure(figs, "local_cca_test");
    if (!r.lag.empty()) {
        o << "## Lag of the motion behind the speech (" << (perFold ? "fold 1's training split" : "training split") << ")\n\n"
             "Correlation of each speech feature's frame-to-frame change at frame t with each axis's at t + lag, over "
             "speaking frames (`headmotion lag`; > 0: the motion follows the speech); the peak per feature and axis, and "
             "the 95 % band of circularly shifted motion, and the chance peak (95th percentile of the shifted motion's largest "
             "|r| over all lags: a peak above it is not one of the many lags' chance excursions). `lag.csv` has every lag.\n\n"
          << embedFigure(figs, "lag") << "| feature | axis | peak lag (ms) | r | chance 95 % | chance peak |\n|---|---|---|---|---|---|\n";
        for (const LagCurve& c : r.lag)
            o << "| " << c.feature << " | " << c.axis << " | " << num(c.peakLagMs(), 0) << " | " << num(c.peakR(), 3) << " | "
              << num(c.chanceLow, 3) << " .. " << num(c.chanceHigh, 3) << " | " << num(c.chancePeak, 3)
              << (c.peakClearsChance() ? " (cleared)" : "") << " |\n";
        o << "\n";
        if (!r.ccaContext.empty()) o << r.ccaContext << "\n\n";
    }

    o << "## Training\n\n";
    for (const auto& line : r.training) o << "- " << line << "\n";
    if (perFold)
        o << "\nA cross-validation trains every model once per fold: fold k's models, predictions, tables and report are "
             "in `folds/fold<k>/` (an experiment folder of its own: open it to view, render or sweep alpha on that fold); "
             "this folder holds the pooled test split (`predictions/<system>_test.csv`, each stretch predicted by its "
             "fold's models; config.json's pieces say which fold).\n";
    else
        o << "\nEvery parameter is in `config.json`; the models (with their normalisers) are in `models/` "
         "(`headmotion predict --models models --system cccae --audio X.wav --out P.csv`). Predictions: "
         "`predictions/<system>_<split>.csv` and `groundtruth_<split>.csv` (time, rx, ry, rz in radians at 100 Hz, "
         "speaking, take). The log is `log.txt`.\n";
}

}  // namespace

void writeReportMarkdown(const std::string& path, const ExperimentResults& r) {
    std::ostringstream o;
    reportIntro(o, r);
    const Figures figs = reportFigures(r);  // laid out once: report.md needs their names and captions
    reportTable1(o, r, figs);
    reportTable2(o, r, figs);
    reportFiguresAndTraining(o, r, figs);
    const std::string text = o.str();
    writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace headmotion
