// `headmotion experiment` in a worker thread for the window: start, progress (stage, fraction,
// time left, parsed from the experiment's progress lines), cancel, and the outcome once.
#pragma once
#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "headmotion/experiment.h"

namespace headmotion::gui {

struct ExperimentStatus {
    bool running = false;
    std::string stage;        // "[3/11] AE (alpha = 0): fine-tuning"
    std::string line;         // the last progress line
    double fraction = 0;      // 0..1
    double secondsLeft = -1;  // < 0: not known yet
};

struct ExperimentOutcome {
    bool ok = false;
    std::string folder;   // the finished experiment (ok)
    std::string message;  // the error or "cancelled ..." (not ok)
    std::vector<std::string> warnings;  // the run's warnings (audio and motion lengths differ, ...)
};

// Where a progress line puts the run: "[k/n] ... epoch e/m ..." → ((k − 1) + e/m) / n.
double progressFraction(const std::string& line, double previous);

class ExperimentJob {
public:
    ~ExperimentJob();  // cancels and joins
    // Starts a run (the options' cancel/progress hooks are set here); false while one runs.
    bool start(ExperimentOptions options);
    void cancel() { cancel_ = true; }
    ExperimentStatus status() const;
    // The outcome of a finished run, once.
    std::optional<ExperimentOutcome> takeOutcome();
    // Running, or finished with an outcome takeOutcome() has not collected yet (the window has
    // not opened the result).
    bool busy() const;

private:
    std::thread worker_;
    std::atomic<bool> cancel_{false}, running_{false};
    mutable std::mutex mutex_;
    ExperimentStatus status_;
    std::optional<ExperimentOutcome> outcome_;
    std::chrono::steady_clock::time_point started_;
    std::vector<std::string> warnings_;  // of the running run (guarded by mutex_)
};

}  // namespace headmotion::gui
