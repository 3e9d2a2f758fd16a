// The evaluation's files (evaluation.h writeEvaluation).
#include <cmath>
#include <optional>
#include <cstdio>
#include <fstream>

#include "headmotion/evaluation.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/pipeline.h"
#include "headmotion/plot.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion {

namespace {

std::string num(double v) {
    if (!std::isfinite(v)) return "nan";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// The field's metrics by name, unit and where a FieldScores holds them.
struct FieldMetric {
    const char* name;
    const char* label;
    const char* unit;
    MetricValue FieldScores::*value;
};
const FieldMetric kFieldMetrics[] = {
    {"bc", "BC", "", &FieldScores::beatConsistency},
    {"jerk", "jerk", "rad/s^3", &FieldScores::jerk},
    {"acceleration", "acceleration", "rad/s^2", &FieldScores::acceleration},
    {"hellinger", "Hellinger (speed)", "", &FieldScores::hellinger},
    {"l1div", "L1div", "rad", &FieldScores::diversity},
};

void writeFieldCsv(const std::string& path, const std::vector<FieldRow>& rows) {
    writeFileAtomically(path, [&](std::ostream& o) {
        o << "system,split,take,metric,unit,value,ci_low,ci_high,frames\n";
        for (const FieldRow& r : rows)
            for (const FieldMetric& m : kFieldMetrics) {
                const MetricValue& v = r.scores.*m.value;
                o << r.system << "," << r.split << "," << (r.take >= 0 ? std::to_string(r.take) : "") << "," << m.name << "," << m.unit << ","
                  << num(v.value) << "," << num(v.low) << "," << num(v.high) << "," << r.scores.frames << "\n";
            }
    });
}

std::string cell(const MetricValue& v, int digits) {
    if (!std::isfinite(v.value)) return "–";
    return fixedText(v.value, digits) + " [" + fixedText(v.low, digits) + ", " + fixedText(v.high, digits) + "]";
}

// The field's metrics, a panel each, two panels a row (the text width of a two-column paper);
// none without a finite value.
std::optional<ReportFigure> fieldFigure(const std::vector<FieldRow>& rows, FieldFrames frames) {
    std::vector<Figure> panels;
    for (const FieldMetric& m : kFieldMetrics) {
        BarChart b;
        b.title = m.label;
        std::string unit = m.unit;  // the CSV's ASCII unit, with real superscripts in print
        for (auto [ascii, sup] : {std::pair{"^2", "\xC2\xB2"}, std::pair{"^3", "\xC2\xB3"}})
            if (auto at = unit.find(ascii); at != std::string::npos) unit.replace(at, 2, sup);
        b.yLabel = unit.empty() ? std::string(m.label) : std::string(m.label) + " (" + unit + ")";
        b.groups = {"test split"};
        for (const FieldRow& r : rows) {
            if (r.take >= 0 || !std::isfinite((r.scores.*m.value).value)) continue;
            const MetricValue& v = r.scores.*m.value;
            b.series.push_back(systemLabel(r.system));
            b.values.push_back({v.value});
            b.errorLow.push_back({v.low});
            b.errorHigh.push_back({v.high});
        }
        if (!b.series.empty()) panels.push_back(drawBarChart(b, {kColumnWidth, 170}));
    }
    if (panels.empty()) return std::nullopt;
    return ReportFigure{"field_metrics", gridOf(panels, 2),
            std::string("The field's metrics of each system on the test split's ") +
                (frames == FieldFrames::kAll ? "every frame" : "speaking frames") +
                " (BC: beat consistency with the audio onsets; jerk and acceleration: mean magnitudes; Hellinger: distance of "
                "the speed histogram from the ground truth's; L1div: mean distance from the mean pose), with 95 % block-bootstrap "
                "intervals (docs/metrics.md)."};
}

// `figures`: what the evaluation's figures/ holds, in report order.
void writeReport(const std::string& path, const Evaluation& ev, const std::vector<ReportFigure>& figures) {
    writeFileAtomically(path, [&](std::ostream& o) {
        const MetricOptions& m = ev.results.config.metrics;
        o << "# Evaluation\n\n";
        if (!ev.sources.empty()) {
            o << "External systems:\n\n";
            for (const std::string& s : ev.sources) o << "- " << s << "\n";
            o << "\n";
        }
        for (const std::string& n : ev.notes) o << "> " << n << "\n";
        if (!ev.notes.empty()) o << "\n";
        o << "## Table 2's metrics (test split, speaking frames)\n\n";
        o << "Local CCA (" << localCcaFitName(m.fit) << ") with its 95 % bootstrap interval; p against the chance of circular shifts.\n\n";
        o << "| system | NMSE | local CCA [95 % CI] | global CCA | p | windows |\n|---|---|---|---|---|---|\n";
        for (const Table2Row& r : ev.results.table2)
            if (r.take < 0)
                o << "| " << systemLabel(r.system) << " | " << fixedText(r.nmse) << " | " << fixedText(r.localCca) << " [" << fixedText(r.low)
                  << ", " << fixedText(r.high) << "] | " << fixedText(r.globalCca) << " | " << fixedText(r.pValue, 4) << " | " << r.windows << " |\n";
        for (const ChanceRow& c : ev.results.chance)
            o << "\nChance (" << c.split << "): mean " << fixedText(c.mean) << ", 95th percentile " << fixedText(c.p95) << " over "
              << c.values.size() << " shifts.\n";
        o << "\n## The field's metrics (test split, " << (ev.fieldFrames == FieldFrames::kAll ? "every frame" : "speaking frames") << ")\n\n";
        o << "Each with a 95 % bootstrap interval over blocks of " << m.window << " frames (docs/metrics.md).\n\n";
        o << "| system | BC | jerk (rad/s³) | acceleration (rad/s²) | Hellinger (speed) | L1div (rad) |\n|---|---|---|---|---|---|\n";
        for (const FieldRow& r : ev.field)
            if (r.take < 0)
                o << "| " << systemLabel(r.system) << " | " << cell(r.scores.beatConsistency, 3) << " | " << cell(r.scores.jerk, 1) << " | "
                  << cell(r.scores.acceleration, 2) << " | " << cell(r.scores.hellinger, 3) << " | " << cell(r.scores.diversity, 4) << " |\n";
        o << "\n";
        for (const ReportFigure& f : figures)
            if (f.name == "table2_test" || f.name == "sd" || f.name == "field_metrics") o << figureMarkdown(f, "figures");
        o << "## Options\n\n" << describeOptions(m) << "\n\n" << describeFieldOptions(ev.fieldOptions) << "\n";
        o << "\nPer take: table2.csv and field_metrics.csv.\n";
    });
}

}  // namespace

void writeEvaluation(const std::string& out, const Evaluation& ev) {
    StagedFolder staged(out);
    const std::string& dir = staged.path();
    writeResultTables(dir, ev.results);
    writeFieldCsv(dir + "/field_metrics.csv", ev.field);
    std::vector<ReportFigure> figures = reportFigures(ev.results);
    if (std::optional<ReportFigure> field = fieldFigure(ev.field, ev.fieldFrames)) figures.push_back(std::move(*field));
    ensureDirectory(dir + "/figures");
    for (const ReportFigure& f : figures) writeFigure(dir + "/figures/" + f.name, f.figure);
    writeReport(dir + "/report.md", ev, figures);
    staged.publish();
}

}  // namespace headmotion
