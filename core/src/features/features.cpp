// Feature sets by name, their column names, and the per-dimension normaliser.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "headmotion/error.h"
#include "headmotion/features.h"

namespace headmotion {

FeatureSet parseFeatureSet(const std::string& name) {
    if (name == "waveform") return FeatureSet::Waveform;
    if (name == "mfcc") return FeatureSet::Mfcc;
    if (name == "fbank") return FeatureSet::Fbank;
    if (name == "f0e") return FeatureSet::F0e;
    throw UsageError("unknown feature set '" + name + "' (expected waveform, mfcc, fbank or f0e)");
}

std::string featureSetName(FeatureSet set) {
    switch (set) {
        case FeatureSet::Waveform: return "waveform";
        case FeatureSet::Mfcc: return "mfcc";
        case FeatureSet::Fbank: return "fbank";
        case FeatureSet::F0e: return "f0e";
    }
    return "?";
}

// "w7": snprintf rather than "w" + to_string, which trips a GCC 12 -Wrestrict false positive.
static std::string numbered(const char* prefix, int i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%d", prefix, i);
    return buf;
}

std::vector<std::string> featureNames(FeatureSet set) {
    std::vector<std::string> names;
    switch (set) {
        case FeatureSet::Waveform:
            for (int i = 0; i < kFrameLength; ++i) names.push_back(numbered("w", i));
            break;
        case FeatureSet::Mfcc: {
            std::vector<std::string> statics;
            for (int i = 1; i <= 12; ++i) statics.push_back(numbered("c", i));
            statics.push_back("energy");
            for (const char* prefix : {"", "d_", "dd_"})
                for (const auto& s : statics) names.push_back(std::string(prefix).append(s));
            break;
        }
        case FeatureSet::Fbank:
            for (int i = 1; i <= 26; ++i) names.push_back(numbered("fb", i));
            names.push_back("energy");
            break;
        case FeatureSet::F0e:
            names = {"lf0", "energy", "d_lf0", "d_energy", "dd_lf0", "dd_energy"};
            break;
    }
    return names;
}

Eigen::MatrixXf computeFeatures(FeatureSet set, const Signal& mono4k) {
    switch (set) {
        case FeatureSet::Waveform: return waveformFrames(mono4k);
        case FeatureSet::Mfcc: return mfcc39(mono4k);
        case FeatureSet::Fbank: return fbank27(mono4k);
        case FeatureSet::F0e: return f0e6(mono4k);
    }
    throw std::invalid_argument("computeFeatures: unknown set");
}

Normaliser Normaliser::fit(const Eigen::MatrixXf& features, const std::vector<uint8_t>& useFrame) {
    const Eigen::Index dims = features.rows(), frames = features.cols();
    if (!useFrame.empty() && Eigen::Index(useFrame.size()) != frames)
        throw std::invalid_argument("Normaliser::fit: useFrame has " + std::to_string(useFrame.size()) +
                                    " entries for " + std::to_string(frames) + " frames");
    // Two passes in double: float sums over 10^5+ frames lose digits, and the variance by
    // E[x^2] - E[x]^2 cancels badly for large offsets such as log energy.
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(dims);
    long count = 0;
    for (Eigen::Index t = 0; t < frames; ++t) {
        if (!useFrame.empty() && !useFrame[std::size_t(t)]) continue;
        sum += features.col(t).cast<double>();
        ++count;
    }
    if (count == 0) throw std::invalid_argument("Normaliser::fit: no frame selected");
    const Eigen::VectorXd mean = sum / double(count);
    Eigen::VectorXd sq = Eigen::VectorXd::Zero(dims);
    for (Eigen::Index t = 0; t < frames; ++t) {
        if (!useFrame.empty() && !useFrame[std::size_t(t)]) continue;
        sq += (features.col(t).cast<double>() - mean).array().square().matrix();
    }
    Normaliser n;
    n.mean = mean.cast<float>();
    n.scale.resize(dims);
    for (Eigen::Index d = 0; d < dims; ++d) {
        const double sd = std::sqrt(sq(d) / double(count));
        // A constant dimension (or one that is constant up to float rounding) carries nothing:
        // scale 1 maps it to ~0 instead of dividing by ~0.
        const bool constant = !(sd > 1e-6 * std::max(1.0, std::abs(mean(d))));
        n.scale(d) = constant ? 1.0f : float(1.0 / sd);
    }
    return n;
}

Eigen::MatrixXf Normaliser::apply(const Eigen::MatrixXf& features) const {
    if (features.rows() != mean.size())
        throw std::invalid_argument("Normaliser::apply: " + std::to_string(features.rows()) +
                                    " dims, normaliser has " + std::to_string(mean.size()));
    return (features.colwise() - mean).array().colwise() * scale.array();
}

}  // namespace headmotion
