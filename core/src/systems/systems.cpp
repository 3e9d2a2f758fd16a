// The system registry (systems.h).
#include "headmotion/systems.h"

namespace headmotion {

namespace {

std::vector<SystemInfo> makeRegistry() {
    struct Base {
        const char *id, *label, *feature;
        unsigned char rgb[3];
    };
    // Tableau-10 hues: distinct for colour-blind readers in most pairs, and print well; the
    // post-filtered version of a system is drawn in a darker shade of its colour.
    const Base bases[] = {{"mfcc", "M_MFCC", "mfcc", {31, 119, 180}},
                          {"ae", "M_AE", "w_ae", {255, 127, 14}},
                          {"cccae", "M_CCCAE", "w_cccae", {44, 160, 44}}};
    std::vector<SystemInfo> out;
    for (int pf = 0; pf < 2; ++pf)
        for (const Base& b : bases) {
            SystemInfo s;
            s.id = std::string(b.id) + (pf ? "_pf" : "");
            s.label = std::string(b.label) + (pf ? " + post-filter" : "");
            s.shortLabel = std::string(b.label) + (pf ? "+PF" : "");
            s.regressor = b.id;
            s.feature = b.feature;
            s.postfiltered = pf == 1;
            for (int c = 0; c < 3; ++c) s.rgb[c] = pf ? (unsigned char)(b.rgb[c] * 3 / 5) : b.rgb[c];
            out.push_back(s);
        }
    return out;
}

}  // namespace

const std::vector<std::string>& alphaSystemIds() {
    static const std::vector<std::string> ids = [] {
        std::vector<std::string> v;
        for (const SystemInfo& s : systemRegistry())
            if (s.regressor == "cccae") v.push_back(s.id);
        return v;
    }();
    return ids;
}

const std::vector<SystemInfo>& systemRegistry() {
    static const std::vector<SystemInfo> registry = makeRegistry();
    return registry;
}

const std::vector<std::string>& regressionIds() {
    static const std::vector<std::string> ids = [] {
        std::vector<std::string> v;
        for (const SystemInfo& s : systemRegistry())
            if (!s.postfiltered) v.push_back(s.id);
        return v;
    }();
    return ids;
}

const SystemInfo* findSystem(const std::string& id) {
    for (const SystemInfo& s : systemRegistry())
        if (s.id == id) return &s;
    return nullptr;
}

bool isGroundTruthName(const std::string& id) {
    return id == "groundtruth" || id == "ground_truth" || id == "reference" || id == "gt" || id == "truth";
}

std::string systemLabel(const std::string& id) {
    if (isGroundTruthName(id)) return "Ground truth";
    const SystemInfo* s = findSystem(id);
    return s ? s->label : id;
}

std::string systemShortLabel(const std::string& id) {
    if (isGroundTruthName(id)) return "Ground truth";
    const SystemInfo* s = findSystem(id);
    return s ? s->shortLabel : id;
}

std::string systemIdList(bool withPostfiltered) {
    std::string out;
    for (const SystemInfo& s : systemRegistry())
        if (withPostfiltered || !s.postfiltered) out += (out.empty() ? "" : ", ") + s.id;
    return out;
}

std::string systemId(const std::string& regressor, bool postfiltered) { return regressor + (postfiltered ? "_pf" : ""); }

std::string embedderFileName(const std::string& regressor) { return regressor + ".hmm"; }
std::string regressorFileName(const std::string& regressor) { return "regression_" + regressor + ".hmm"; }
std::string postfilterFileName() { return "postfilter.hmm"; }
std::string pretrainedFileName() { return "pretrained.hmm"; }

const std::vector<std::string>& embedderIds() {
    static const std::vector<std::string> ids = [] {
        std::vector<std::string> v;
        for (const SystemInfo& s : systemRegistry())
            if (!s.postfiltered && s.feature.rfind("w_", 0) == 0) v.push_back(s.id);
        return v;
    }();
    return ids;
}

std::vector<std::string> modelFileNames(const std::string& system) {
    const SystemInfo* s = findSystem(system);
    if (!s) return {};
    std::vector<std::string> files;
    for (const std::string& e : embedderIds())
        if (e == s->regressor) files.push_back(embedderFileName(e));
    files.push_back(regressorFileName(s->regressor));
    if (s->postfiltered) files.push_back(postfilterFileName());
    return files;
}

}  // namespace headmotion
