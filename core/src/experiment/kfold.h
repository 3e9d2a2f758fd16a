// The cross-validation's run (experiment.h describes it), called by runExperiment when
// options.split is kfold:K with fold == 0.
#pragma once
#include "headmotion/experiment.h"

namespace headmotion {

ExperimentResults runKfoldExperiment(const ExperimentOptions& options);

}  // namespace headmotion
