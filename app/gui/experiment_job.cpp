#include "experiment_job.h"

#include <cstdio>
#include <exception>

namespace headmotion::gui {

double progressFraction(const std::string& line, double previous) {
    int stage = 0, stages = 0;
    if (std::sscanf(line.c_str(), "[%d/%d]", &stage, &stages) != 2 || stages <= 0 || stage < 1) return previous;
    double within = 0;
    const std::size_t e = line.find(" epoch ");
    int epoch = 0, epochs = 0;
    if (e != std::string::npos && std::sscanf(line.c_str() + e, " epoch %d/%d", &epoch, &epochs) == 2 && epochs > 0)
        within = std::min(1.0, double(epoch) / epochs);
    const double f = (double(stage - 1) + within) / stages;
    return std::max(previous, std::min(1.0, f));  // models within a stage restart their epochs
}

ExperimentJob::~ExperimentJob() {
    cancel_ = true;
    if (worker_.joinable()) worker_.join();
}

bool ExperimentJob::start(ExperimentOptions options) {
    if (running_) return false;
    if (worker_.joinable()) worker_.join();
    cancel_ = false;
    running_ = true;
    started_ = std::chrono::steady_clock::now();
    {
        std::lock_guard<std::mutex> lock(mutex_);
        status_ = ExperimentStatus{};
        status_.running = true;
        status_.stage = "starting";
        outcome_.reset();
        warnings_.clear();
    }
    options.warning = [this](const std::string& w) {
        std::lock_guard<std::mutex> lock(mutex_);
        warnings_.push_back(w);
    };
    options.cancel = &cancel_;
    options.progress = [this](const std::string& line) {
        std::lock_guard<std::mutex> lock(mutex_);
        status_.line = line;
        if (line.find(" epoch ") == std::string::npos) status_.stage = line.substr(0, line.find("  ("));
        status_.fraction = progressFraction(line, status_.fraction);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
        status_.secondsLeft = status_.fraction > 0.02 ? elapsed * (1.0 - status_.fraction) / status_.fraction : -1;
    };
    worker_ = std::thread([this, options = std::move(options)] {
        ExperimentOutcome o;
        try {
            runExperiment(options);
            o.ok = true;
            o.folder = options.outDir;
        } catch (const Cancelled& e) {
            o.message = std::string("experiment ") + e.what() + "; earlier results left as they were";
        } catch (const std::exception& e) {
            o.message = std::string("experiment: ") + e.what();
        }
        std::lock_guard<std::mutex> lock(mutex_);
        o.warnings = warnings_;
        outcome_ = o;
        status_.running = false;
        running_ = false;
    });
    return true;
}

ExperimentStatus ExperimentJob::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

bool ExperimentJob::busy() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_.running || outcome_.has_value();
}

std::optional<ExperimentOutcome> ExperimentJob::takeOutcome() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<ExperimentOutcome> o;
    o.swap(outcome_);
    return o;
}

}  // namespace headmotion::gui
