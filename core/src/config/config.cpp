// ExperimentConfig <-> JSON. One table of fields drives both directions, so a key cannot be
// written without being readable (and the other way round).
#include "headmotion/config.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/table.h"

namespace headmotion {

using nlohmann::ordered_json;

namespace {

// A visitor over the fields of a section: the writer fills a JSON object, the reader takes the
// keys it knows from one and reports the rest.
struct Section {
    ordered_json* out = nullptr;        // writing
    const ordered_json* in = nullptr;   // reading
    std::string file, prefix;
    std::vector<std::string> known;

    std::string key(const std::string& k) const { return prefix.empty() ? k : prefix + "." + k; }
    [[noreturn]] void fail(const std::string& k, const std::string& what) const {
        failInput(file, "key " + key(k), what);
    }
    const ordered_json* find(const std::string& k) {
        known.push_back(k);
        if (!in) return nullptr;
        auto it = in->find(k);
        return it == in->end() ? nullptr : &*it;
    }

    void field(const std::string& k, int& v, long lo, long hi) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_number_integer()) fail(k, "expected an integer");
            const long long x = j->get<long long>();
            if (x < lo || x > hi) fail(k, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
            v = int(x);
        }
    }
    void field(const std::string& k, uint64_t& v) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_number_integer() || (j->is_number_integer() && !j->is_number_unsigned() && j->get<long long>() < 0))
                fail(k, "expected a non-negative integer");
            v = j->get<uint64_t>();
        }
    }
    void field(const std::string& k, double& v, double lo, double hi) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_number()) fail(k, "expected a number");
            const double x = j->get<double>();
            if (!(x >= lo && x <= hi)) {
                std::ostringstream s;
                s << "expected a number in [" << lo << ", " << hi << "], got " << x;
                fail(k, s.str());
            }
            v = x;
        }
    }
    void field(const std::string& k, bool& v) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_boolean()) fail(k, "expected true or false");
            v = j->get<bool>();
        }
    }
    void field(const std::string& k, std::string& v, const std::vector<std::string>& allowed = {}) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_string()) fail(k, "expected a string");
            const std::string x = j->get<std::string>();
            if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), x) == allowed.end()) {
                std::string list;
                for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
                fail(k, "expected one of " + list + ", got \"" + x + "\"");
            }
            v = x;
        }
    }
    void field(const std::string& k, nn::Activation& v) {
        if (out) (*out)[k] = nn::activationName(v);
        if (const auto* j = find(k)) {
            if (!j->is_string()) fail(k, "expected an activation name (linear, tanh, relu, sigmoid)");
            auto a = nn::parseActivation(j->get<std::string>());
            if (!a) fail(k, "unknown activation \"" + j->get<std::string>() + "\" (linear, tanh, relu, sigmoid)");
            v = *a;
        }
    }
    void field(const std::string& k, std::vector<int>& v, int lo, int hi, bool allowEmpty) {
        if (out) (*out)[k] = v;
        if (const auto* j = find(k)) {
            if (!j->is_array()) fail(k, "expected an array of integers");
            std::vector<int> x;
            for (const auto& e : *j) {
                if (!e.is_number_integer()) fail(k, "expected an array of integers");
                const long long n = e.get<long long>();
                if (n < lo || n > hi) fail(k, "layer width " + std::to_string(n) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
                x.push_back(int(n));
            }
            if (x.empty() && !allowEmpty) fail(k, "expected at least one width");
            v = x;
        }
    }
    void field(const std::string& k, LocalCcaFit& v) {
        if (out) (*out)[k] = localCcaFitName(v);
        if (const auto* j = find(k)) {
            if (!j->is_string()) fail(k, "expected window, sequence or train");
            const std::string x = j->get<std::string>();
            for (LocalCcaFit f : kLocalCcaFits)
                if (x == localCcaFitName(f)) {
                    v = f;
                    return;
                }
            fail(k, "unknown local CCA fit \"" + x + "\" (window, sequence or train)");
        }
    }
    // Frames of context, or "auto" (kCcaContextAuto).
    void contextField(const std::string& k, int& v, int hi) {
        if (out) {
            if (v == kCcaContextAuto) (*out)[k] = "auto";
            else (*out)[k] = v;
        }
        if (const auto* j = find(k)) {
            if (j->is_string() && j->get<std::string>() == "auto") {
                v = kCcaContextAuto;
                return;
            }
            if (!j->is_number_integer() || j->get<long long>() < 0 || j->get<long long>() > hi)
                fail(k, "expected \"auto\" or an integer in [0, " + std::to_string(hi) + "] (frames)");
            v = int(j->get<long long>());
        }
    }
    // A nested section: `visit` is called on it; reading requires an object.
    void section(const std::string& k, const std::function<void(Section&)>& visit) {
        Section s;
        s.file = file;
        s.prefix = key(k);
        if (out) {
            (*out)[k] = ordered_json::object();
            s.out = &(*out)[k];
        }
        if (const auto* j = find(k)) {
            if (!j->is_object()) fail(k, "expected an object");
            s.in = j;
        }
        visit(s);
        s.finish();
    }
    void finish() const {
        if (!in) return;
        for (auto it = in->begin(); it != in->end(); ++it)
            if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
                std::string list;
                for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
                failInput(file, "key " + key(it.key()), "unknown key (known here: " + list + ")");
            }
    }
};

void visitTraining(Section& s, TrainingConfig& t) {
    s.field("epochs", t.epochs, 0, 100000);
    s.field("batch", t.batch, 1, 1 << 20);
    s.field("patience", t.patience, 0, 100000);
    s.field("pretrain_epochs", t.pretrainEpochs, 0, 100000);
    s.field("learning_rate", t.learningRate, 1e-12, 10.0);
}

void visit(Section& s, ExperimentConfig& c) {
    s.section("framing", [&](Section& f) {
        f.field("analysis_rate", c.analysisRate, 1, 1000000);
        f.field("frame_length", c.frameLength, 1, 1000000);
        f.field("frame_shift", c.frameShift, 1, 1000000);
    });
    s.section("vad", [&](Section& v) {
        v.field("above_floor_db", c.vad.aboveFloorDb, 0.0, 200.0);
        v.field("below_speech_db", c.vad.belowSpeechDb, 0.0, 200.0);
        v.field("hangover_frames", c.vad.hangoverFrames, 0, 100000);
        v.field("min_speech_frames", c.vad.minSpeechFrames, 0, 100000);
    });
    s.section("motion", [&](Section& m) {
        m.field("joint", c.motion.joint);
        m.field("relative_to", c.motion.relativeTo);
    });
    s.section("cccae", [&](Section& a) {
        a.field("encoder_hidden", c.cccae.encoderHidden, 1, 65536, true);
        a.field("bottleneck", c.cccae.bottleneck, 1, 65536);
        a.field("hidden_activation", c.cccae.hiddenActivation);
        a.field("code_activation", c.cccae.codeActivation);
        a.field("output_activation", c.cccae.outputActivation);
        a.field("alpha", c.cccae.alpha, 0.0, 1e6);
        a.field("cca_components", c.cccae.ccaComponents, 1, 3);
        a.field("cca_reg", c.cccae.ccaReg, 0.0, 1e3);
        a.field("cca_batching", c.cccae.ccaBatching, {"random", "consecutive"});
        a.contextField("cca_context", c.cccae.ccaContext, kMaxCcaContextFrames);
        a.field("mu_law", c.cccae.muLaw, 0.0, 1e6);
        a.section("train", [&](Section& t) { visitTraining(t, c.cccae.train); });
    });
    s.section("regression", [&](Section& r) {
        r.field("context", c.regression.context, 0, 1000);
        r.field("hidden", c.regression.hidden, 1, 65536, true);
        r.field("hidden_activation", c.regression.hiddenActivation);
        r.field("output_activation", c.regression.outputActivation);
        r.field("pretrain_frames", c.regression.pretrainFrames, 1, 1 << 24);
        r.field("input_dropout", c.regression.inputDropout, 0.0, 0.95);
        r.field("stop_on", c.regression.stopOn, {"local_cca", "mse"});
        r.section("train", [&](Section& t) { visitTraining(t, c.regression.train); });
    });
    s.section("postfilter", [&](Section& p) {
        p.field("window", c.postfilter.window, 2, 100000);
        p.field("hidden", c.postfilter.hidden, 1, 65536, false);
        p.field("hidden_activation", c.postfilter.hiddenActivation);
        p.field("code_activation", c.postfilter.codeActivation);
        p.field("output_activation", c.postfilter.outputActivation);
        p.field("corruption", c.postfilter.corruption, {"jitter", "none"});
        p.field("jitter", c.postfilter.jitter, 0.0, 100.0);
        p.field("train_hop", c.postfilter.trainHop, 1, 100000);
        p.field("apply_hop", c.postfilter.applyHop, 1, 100000);
        p.section("train", [&](Section& t) { visitTraining(t, c.postfilter.train); });
    });
    s.section("metrics", [&](Section& m) {
        m.field("window", c.metrics.window, 2, 1 << 24);
        m.field("hop", c.metrics.hop, 1, 1 << 24);
        m.field("components", c.metrics.components, 1, 3);
        m.field("reg", c.metrics.reg, 0.0, 1e3);
        m.field("bootstrap", c.metrics.bootstrap, 1, 1000000);
        m.field("shifts", c.metrics.shifts, 1, 100000);
        m.field("seed", c.metrics.seed);
        m.field("frame_rate", c.metrics.frameRate, 1e-3, 1e6);
        m.section("local_cca", [&](Section& l) { l.field("fit", c.metrics.fit); });
    });
    s.field("seed", c.seed);
    s.field("threads", c.threads, 0, 1024);
    s.field("quick", c.quick);
    s.field("quick_epochs", c.quickEpochs, 0, 100000);
}

}  // namespace

void validateConfig(const ExperimentConfig& c, const std::string& name) {
    if (c.analysisRate != kAnalysisRate || c.frameLength != kFrameLength || c.frameShift != kFrameShift)
        failInput(name, "key framing", "the framing is fixed at 4000 Hz, 100-sample windows, 40-sample shift "
                                       "(the paper's); got " + std::to_string(c.analysisRate) + ", " +
                                           std::to_string(c.frameLength) + ", " + std::to_string(c.frameShift));
    if (c.cccae.train.batch < 2 * c.cccae.bottleneck)
        failInput(name, "key cccae.train.batch",
                  "the CCA batch (" + std::to_string(c.cccae.train.batch) + ") must be at least twice the bottleneck (" +
                      std::to_string(c.cccae.bottleneck) + "); 500 or more is advised");
    if (c.cccae.ccaComponents > c.cccae.bottleneck)
        failInput(name, "key cccae.cca_components", "more components than bottleneck units");
    if (c.metrics.hop > c.metrics.window)
        failInput(name, "key metrics.hop", "hop larger than the window leaves frames unevaluated");
    if (c.metrics.shifts < 20)
        failInput(name, "key metrics.shifts", "at least 20 circular shifts are needed for a chance distribution, got " +
                                                  std::to_string(c.metrics.shifts));
}

VadConfig vadOfConfig(const std::string& json, const std::string& name) {
    if (json.empty()) return {};
    try {
        return parseConfig(json, name).vad;
    } catch (const InputError&) {
        return {};  // a config from another version
    }
}

ExperimentConfig parseConfig(const std::string& text, const std::string& name, const ExperimentConfig& base) {
    ordered_json j;
    try {
        j = ordered_json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        failInput(name, "byte " + std::to_string(e.byte), std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) failInput(name, "", "expected a JSON object at the top");
    // "data" is what an experiment recorded about its inputs (takes, split pieces): not a
    // setting, so a config.json written by `experiment` can be passed back with --config.
    j.erase("data");
    // A config recorded by format version 1 was scored with the per-window fit, the only one then.
    const bool version1 = j.contains("format_version") && j["format_version"] == 1;
    const bool hasFit = j.contains("metrics") && j["metrics"].is_object() && j["metrics"].contains("local_cca");
    if (j.contains("format_version")) {
        const ordered_json& v = j["format_version"];
        if (!v.is_number_unsigned() || v.get<uint64_t>() < 1)
            failInput(name, "key format_version", "expected a positive integer, got " + v.dump());
        if (v.get<uint64_t>() > kConfigFormatVersion)
            failInput(name, "key format_version", "version " + v.dump() + " is newer than this build reads (" +
                                                      std::to_string(kConfigFormatVersion) + "): use a newer headmotion");
        j.erase("format_version");
    }
    ExperimentConfig c = base;
    if (version1 && !hasFit) c.metrics.fit = LocalCcaFit::kWindow;
    Section s;
    s.in = &j;
    s.file = name;
    visit(s, c);
    s.finish();
    validateConfig(c, name);
    return c;
}

ExperimentConfig loadConfig(const std::string& path) {
    return parseConfig(readTextFile(path, std::size_t(1) << 30, "config"), path);
}

std::string configJson(const ExperimentConfig& config) {
    ExperimentConfig c = config;
    ordered_json j = ordered_json::object();
    j["format_version"] = kConfigFormatVersion;
    Section s;
    s.out = &j;
    visit(s, c);
    return j.dump(2) + "\n";
}

ExperimentConfig quickConfig(const ExperimentConfig& config) {
    ExperimentConfig c = config;
    c.quick = true;
    for (TrainingConfig* t : {&c.cccae.train, &c.regression.train, &c.postfilter.train}) {
        t->epochs = std::min(t->epochs, c.quickEpochs);
        t->pretrainEpochs = std::min(t->pretrainEpochs, 1);
        t->patience = std::min(t->patience, 2);
    }
    c.regression.pretrainFrames = std::min(c.regression.pretrainFrames, 4096);
    c.metrics.bootstrap = std::min(c.metrics.bootstrap, 200);
    return c;
}

}  // namespace headmotion
