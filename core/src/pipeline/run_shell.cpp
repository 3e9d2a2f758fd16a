// The run shell shared by every run that writes a results folder (pipeline.h).
#include <cmath>
#include <filesystem>
#include <sstream>

#include "headmotion/error.h"
#include "headmotion/pipeline.h"

namespace headmotion {

std::string fixedText(double v, int digits) {
    if (!std::isfinite(v)) return "nan";
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

std::string durationText(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0) return "?";
    const long s = long(seconds + 0.5);
    std::ostringstream o;
    if (s >= 3600) o << s / 3600 << "h";
    if (s >= 60) o << (s / 60) % 60 << "m";
    o << s % 60 << "s";
    return o.str();
}

namespace {

const std::string& requireOut(const ExperimentOptions& o) {
    if (o.outDir.empty()) throw UsageError("experiment: --out is needed");
    return o.outDir;
}

}  // namespace

RunShell::RunShell(const ExperimentOptions& options, int stages, Staging staging, std::string (ExperimentPaths::*logFile)() const)
    : options_(options), staged_(requireOut(options), staging), stages_(stages) {
    file_.open((ExperimentPaths{staged_.path()}.*logFile)());
}

void RunShell::log(const std::string& line) {
    if (file_) {
        file_ << line << "\n";
        file_.flush();
    }
    if (options_.log) options_.log(line);
}

void RunShell::progress(const std::string& line) {
    if (options_.progress) options_.progress(line);
}

std::string RunShell::stageTag() const { return "[" + std::to_string(stage_) + "/" + std::to_string(stages_) + "]"; }

void RunShell::stage(const std::string& name) {
    checkCancel();
    ++stage_;
    stageName_ = name;
    const std::string line = stageTag() + " " + name + "  (" + durationText(seconds()) + " elapsed)";
    log(line);
    progress(line);
}

void RunShell::checkCancel() const {
    if (options_.cancel && options_.cancel->load()) throw Cancelled("cancelled during " + stageName_);
}

void RunShell::requireNotCancelled(bool cancelled) const {
    if (cancelled) throw Cancelled("cancelled during " + stageName_);
}

TrainHooks RunShell::hooks(int threads) {
    TrainHooks h;
    h.threads = threads;
    h.cancel = options_.cancel;
    h.onEpoch = [this](const nn::EpochReport& r) {
        std::ostringstream s;
        s << stageTag() << " " << r.modelName << " epoch " << r.epoch << "/" << r.maxEpochs << " loss " << fixedText(r.trainLoss, 4);
        if (std::isfinite(r.validLoss)) s << " valid " << fixedText(r.validLoss, 4) << (r.improved ? "*" : "");
        for (const auto& [k, v] : r.metrics)
            if (k == "cca" || k == "valid_cca") s << " " << k << " " << fixedText(v, 3);
        s << " | " << fixedText(r.seconds, 1) << " s/epoch, <= " << durationText(r.seconds * (r.maxEpochs - r.epoch)) << " left in this model";
        log(s.str());
        progress(s.str());
    };
    return h;
}

double RunShell::seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

void RunShell::publish() {
    checkCancel();
    const std::filesystem::path out = std::filesystem::absolute(options_.outDir).lexically_normal();
    log("done in " + durationText(seconds()) + "; results in " + out.string());
    file_.close();
    staged_.publish();
}

}  // namespace headmotion
