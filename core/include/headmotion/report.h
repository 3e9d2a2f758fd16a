// The experiment's results as values, and their files: table1.csv, table2.csv, sd.csv,
// chance.csv, report.md (the paper's tables beside ours, the metric definitions) and the PNG
// figures (Figure-2-style SD bars, local CCA over time) via plot.h.
//
//   ExperimentResults r = ...;            // filled by runExperiment (experiment.h)
//   writeResultTables(dir, r);            // table1.csv, table2.csv, sd.csv, chance.csv, lag.csv
//   writeFigures(dir + "/figures", r);    // sd.png, local_cca_test.png, chance_test.png, lag.png
//   writeReportMarkdown(dir + "/report.md", r);
#pragma once
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/lag.h"
#include "headmotion/metrics.h"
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
void writeFigures(const std::string& dir, const ExperimentResults& results);
void writeReportMarkdown(const std::string& path, const ExperimentResults& results);
// The lag analysis as a figure (lag.png): a panel per feature, r against the lag per axis, the
// chance band's top, the zero lag.
void writeLagPng(const std::string& path, const std::vector<LagCurve>& curves);

}  // namespace headmotion
