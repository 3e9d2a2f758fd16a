// The experiment's results as values, and their files: table1.csv, table2.csv, sd.csv,
// chance.csv, report.md (the paper's tables beside ours, the metric definitions) and the
// figures (plot.h: each as PDF, SVG and PNG), each with its caption.
//
//   ExperimentResults r = ...;            // filled by runExperiment (experiment.h)
//   writeResultTables(dir, r);            // table1.csv, table2.csv, sd.csv, chance.csv, lag.csv
//   writeFigures(dir + "/figures", r);    // sd, local_cca_test, table1_test, table2_test, lag
//   writeReportMarkdown(dir + "/report.md", r);
//
// Figures label systems by the paper's names (systems.h) and are sized for one column of a
// two-column paper (two panels side by side: the text width); docs/figures.md.
#pragma once
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/lag.h"
#include "headmotion/metrics.h"
#include "headmotion/plot.h"
#include "headmotion/result_rows.h"

namespace headmotion {

// Table 2's row of a prediction's scores (pValue NaN: the caller adds it against its chance).
Table2Row table2Row(const std::string& system, const std::string& split, int take, const PredictionScore& score);

struct ExperimentResults {
    ExperimentConfig config;
    std::vector<std::string> takes;          // "A.wav : M.bvh"
    std::string split;                       // the --split text
    std::vector<SplitSummary> splits;
    std::vector<Table1Row> table1;
    std::vector<Table2Row> table2;
    std::vector<ChanceRow> chance;
    std::vector<FitRow> fits;                // every split pooled, under each local-CCA definition
    std::vector<SdRow> sd;
    std::vector<LocalCcaCurve> curves;       // test split, ground truth vs each system
    std::vector<LagCurve> lag;               // the training split's lag analysis (lag.h)
    std::string ccaContext;                  // the CCCAE's CCA context and why (cca_context.h); "" = 0 as given
    std::vector<std::string> training;       // one line per trained model (epochs, losses)
    double seconds = 0;                      // wall time of the run
    std::string commandLine;
};

void writeResultTables(const std::string& dir, const ExperimentResults& results);
void writeReportMarkdown(const std::string& path, const ExperimentResults& results);

// A figure of a report: its file stem, the drawing and a one-sentence caption saying what it
// shows and how it was computed (split, frames, windows).
struct ReportFigure {
    std::string name;  // "sd": written as sd.pdf, sd.svg, sd.png
    Figure figure;
    std::string caption;
};
// The experiment's figures: those the results have data for, in report order.
std::vector<ReportFigure> reportFigures(const ExperimentResults& results);
// Writes reportFigures into `dir` (created).
void writeFigures(const std::string& dir, const ExperimentResults& results);
// report.md's lines for a figure in `folder` (relative to the report): the PNG, the caption,
// links to the PDF and SVG.
std::string figureMarkdown(const ReportFigure& figure, const std::string& folder);
// The lag analysis ("lag"): a panel per feature, r against the lag per axis, each axis's chance
// 97.5 % line, the zero lag.
ReportFigure lagFigure(const std::vector<LagCurve>& curves);

}  // namespace headmotion
