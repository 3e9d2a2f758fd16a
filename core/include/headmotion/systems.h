// The one list of systems (the paper's M_MFCC, M_AE, M_CCCAE and their post-filtered
// versions): the id used in files and on the command line, the paper's label, the input
// feature and the colour every chart and the viewer draw it in.
//
//   for (const SystemInfo& s : systemRegistry()) ...       // mfcc, ae, cccae, mfcc_pf, ...
//   systemLabel("cccae_pf")  == "M_CCCAE + post-filter"
//   findSystem("nope")       == nullptr
#pragma once
#include <string>
#include <vector>

namespace headmotion {

struct SystemInfo {
    std::string id;          // "mfcc", "ae", "cccae", "mfcc_pf", "ae_pf", "cccae_pf"
    std::string label;       // the paper's name: "M_CCCAE", "M_CCCAE + post-filter"
    std::string shortLabel;  // for tight spaces: "M_CCCAE+PF"
    std::string regressor;   // the regression it is made by: "mfcc", "ae", "cccae"
    std::string feature;     // that regression's input feature: "mfcc", "w_ae", "w_cccae"
    bool postfiltered = false;
    unsigned char rgb[3] = {0, 0, 0};
};

// Regressions first, in the paper's order, then the post-filtered versions in the same order.
const std::vector<SystemInfo>& systemRegistry();
// The three regressions' ids: mfcc, ae, cccae.
const std::vector<std::string>& regressionIds();
// The systems an alpha changes (made by M_CCCAE): cccae, cccae_pf. The alpha sweep retrains them.
const std::vector<std::string>& alphaSystemIds();
// nullptr for an unknown id.
const SystemInfo* findSystem(const std::string& id);
// The label of a system id; "Ground truth" for the ground truth (groundtruth, reference, gt);
// an unknown id is returned as it is.
std::string systemLabel(const std::string& id);
std::string systemShortLabel(const std::string& id);
// "mfcc, ae, cccae" style list for messages.
std::string systemIdList(bool withPostfiltered = true);
// The id of `regressor`'s output with or without the post-filter.
std::string systemId(const std::string& regressor, bool postfiltered);
bool isGroundTruthName(const std::string& id);

// The saved models' file names in an experiment's models/ folder, spelled here alone:
//   embedderFileName("cccae")   == "cccae.hmm"             the waveform autoencoder of ae, cccae
//   regressorFileName("cccae")  == "regression_cccae.hmm"  the regression net of any regression id
//   postfilterFileName()        == "postfilter.hmm"
//   pretrainedFileName()        == "pretrained.hmm"        the layer-wise pre-trained autoencoder
std::string embedderFileName(const std::string& regressor);
std::string regressorFileName(const std::string& regressor);
std::string postfilterFileName();
std::string pretrainedFileName();
// The regressions whose input is an embedder's bottleneck (ae, cccae), not a fixed feature.
const std::vector<std::string>& embedderIds();
// The files `system`'s predictions are made from, in that order: its regression's embedder
// when it has one, the regressor, and the post-filter when the system is post-filtered.
// Empty for an unknown id.
std::vector<std::string> modelFileNames(const std::string& system);

}  // namespace headmotion
