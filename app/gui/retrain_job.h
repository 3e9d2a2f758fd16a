// The alpha slider's worker: loads the experiment's models and data (retrain.h) in a thread,
// then retrains for each requested (alpha, epochs), newest request first (a running retrain is
// cancelled between batches when another comes). A cached alpha is answered at once, on the
// calling thread. The window polls for new predictions every frame.
#pragma once
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "headmotion/retrain.h"

namespace headmotion::gui {

struct RetrainUpdate {
    double alpha = 0;
    bool final = false;  // the finished (or cached) result; else an epoch's snapshot
    std::map<std::string, Eigen::MatrixXf> predictions;  // "cccae", "cccae_pf"
};

class RetrainJob {
public:
    // Starts loading `dir`/models, config.json, ground truth and take audio in the worker.
    explicit RetrainJob(const std::string& dir, int threads = 1);
    ~RetrainJob();
    void request(double alpha, int epochs);
    std::optional<RetrainUpdate> poll();  // the newest update since the last poll
    std::string status() const;           // "loading", "ready", "alpha 0.50: CCCAE epoch 3/10", an error
    bool ready() const { return ready_; }
    bool busy() const { return busy_; }    // loading, training or a request waiting
    bool failed() const { return failed_; }
    double loadedAlpha() const { return loadedAlpha_; }

private:
    void run(std::string dir);
    void post(RetrainUpdate u);
    void setStatus(const std::string& s);

    int threads_;
    std::unique_ptr<Retrainer> retrainer_;
    std::thread worker_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::optional<std::pair<double, int>> pending_;
    std::optional<RetrainUpdate> update_;
    std::string status_ = "loading the models";
    std::atomic<bool> cancel_{false}, quit_{false}, ready_{false}, failed_{false}, busy_{true};
    std::atomic<double> loadedAlpha_{0};
};

}  // namespace headmotion::gui
