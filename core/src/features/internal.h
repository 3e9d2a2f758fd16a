// Helpers shared by the feature sources (not public API).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "headmotion/audio.h"

namespace headmotion::detail {

// std::invalid_argument unless the signal is mono at 4000 Hz; `who` names the caller.
void requireAnalysisSignal(const Signal& signal, const char* who);

// Log frame energy as SPTK's mfcc computes it: log(sum x^2) of the frame's raw samples times
// `scale`, floored at `energyFloor` (energyFloor <= 0: SPTK's -1e10 for a zero sum).
std::vector<float> frameLogEnergy(const Signal& mono4k, double scale, double energyFloor);

// Centred moving average of `length` frames (t - length/2 .. t + (length-1)/2), averaging only
// the frames that exist at the edges.
std::vector<double> movingAverage(const std::vector<double>& x, int length);

// deltas() writing into rows of an existing matrix (no temporary the size of the output: on
// these machines first-touching fresh memory costs more than computing the features).
void deltasInto(const Eigen::Ref<const Eigen::MatrixXf>& statics, const std::vector<std::vector<double>>& windows,
                Eigen::Ref<Eigen::MatrixXf> out);

}  // namespace headmotion::detail
