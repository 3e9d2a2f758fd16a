// The paper's whole evaluation in one call: `headmotion experiment`.
//
//   ExperimentOptions o;
//   o.takes = {parseTake("a.wav:a.bvh")};  o.split = parseSplit("time:0.7,0.15,0.15");
//   o.outDir = "out/experiment";  o.config = ExperimentConfig{};
//   ExperimentResults r = runExperiment(o);
//
// Steps (each a stage of pipeline.h): load each take (audio → 4 kHz mono; motion → 100 Hz
// rotation vectors of the head; durations aligned to the shorter), speaking mask (VAD on the
// audio, or the take's segments file), split into pieces (whole takes, or each take cut in time;
// kfold:K is K such runs and their pooled test split, below), features (waveform, MFCC-39,
// FBank-27, F0+E-6); pre-train the waveform autoencoder once, fine-tune it with alpha = 0 (AE)
// and with alpha (CCCAE); extract W_AE and W_CCCAE; train M_MFCC, M_AE, M_CCCAE on ±25 frames of
// their features; the post-filter on clean training motion; predict every piece; score: Table 1
// (local CCA of each feature with the motion, chance-corrected), Table 2 (NMSE, local CCA with a
// bootstrap interval, global CCA, p-value against the chance distribution of circular shifts),
// SD per axis (Figure 2); write figures, report, models.
//
// Outputs go to "<outDir>.tmp-<pid>" and the folder is renamed to outDir only when everything
// is written; an existing outDir is replaced only then (kept until that moment), so a failed or
// cancelled run leaves it untouched, and parent folders the run created are removed again.
// Metrics use only the speaking frames of each split. A split holding several pieces (takes,
// or one piece per take) is scored by the pipeline's scorer: local-CCA windows inside each
// piece, pooled window by window, so no window straddles a take boundary.
//
// CROSS-VALIDATION (`--split kfold:K`, split.fold == 0; the fold rule: run_spec.h): fold k is an
// ordinary experiment with the pieces above, written as a complete folder DIR/folds/fold<k>/
// (its own models, tables, report; the viewer, render and the alpha sweep open it as any
// experiment: each fold's test stretch with the models that never saw it). DIR itself holds
// the pooled result:
//   config.json        the "data" pieces are the folds' test stretches in time order (take,
//                      start), each with "fold": k; no train/valid pieces
//   groundtruth_test.csv, predictions/<system>_test.csv   those pieces' rows, each predicted
//                      by its own fold's models: everything that reads a test split works
//   table2.csv         pooled rows (split "test", take empty; a row per take when the takes
//                      are several) and per-fold rows (split "fold1" … "foldK")
//   table1.csv         the same for the speech features (W features from each fold's own AE
//                      and CCCAE)
//   chance.csv         "test" pooled (shift = the draw number: the i-th shift of every
//                      stretch), "fold<k>" with the fold's own shifts
//   sd.csv, figures/, report.md   the pooled numbers
//   no models/         a cross-validation has K models; they are in folds/fold<k>/models
// POOLING (the pipeline's scorer, pipeline.h, over pooled.h): local-CCA windows are laid in
// each test piece on its own, so none straddles a fold (or take) boundary, and the pooled mean, bootstrap interval and window count
// are over all of them; the chance value of draw i pools, window by window, the i-th circular
// shift within every piece; NMSE and global CCA are over all pooled frames. A fold's row pools
// that fold's pieces the same way, so the pooled windows are the sum of the folds'.
#pragma once
#include "headmotion/report.h"
#include "headmotion/run_spec.h"

namespace headmotion {

ExperimentResults runExperiment(const ExperimentOptions& options);

}  // namespace headmotion
