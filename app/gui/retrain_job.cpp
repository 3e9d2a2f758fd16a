#include "retrain_job.h"

#include <cstdio>
#include <exception>
#include <filesystem>

#include "headmotion/config.h"
#include "headmotion/models.h"

namespace headmotion::gui {

RetrainJob::RetrainJob(const std::string& dir, int threads) : threads_(threads) {
    worker_ = std::thread([this, dir] { run(dir); });
}

RetrainJob::~RetrainJob() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        quit_ = true;
        cancel_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
}

void RetrainJob::setStatus(const std::string& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = s;
}

std::string RetrainJob::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

void RetrainJob::post(RetrainUpdate u) {
    std::lock_guard<std::mutex> lock(mutex_);
    update_ = std::move(u);
}

std::optional<RetrainUpdate> RetrainJob::poll() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<RetrainUpdate> u;
    u.swap(update_);
    return u;
}

void RetrainJob::request(double alpha, int epochs) {
    if (ready_) {
        if (const RetrainResult* c = retrainer_->cached(alpha, epochs)) {
            std::lock_guard<std::mutex> lock(mutex_);
            pending_.reset();
            cancel_ = true;  // a retrain for another alpha is no longer wanted
            update_ = RetrainUpdate{alpha, true, c->predictions};
            char text[96];
            std::snprintf(text, sizeof text, "alpha %.2f: from the cache", alpha);
            status_ = text;
            return;
        }
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        pending_ = {alpha, epochs};
        cancel_ = true;
        busy_ = true;
    }
    wake_.notify_all();
}

void RetrainJob::run(std::string dir) {
    namespace fs = std::filesystem;
    try {
        ModelSet models = loadModels((fs::path(dir) / "models").string());
        const fs::path config = fs::path(dir) / "config.json";
        ExperimentConfig c = fs::exists(config) ? loadConfig(config.string()) : ExperimentConfig{};
        c.threads = threads_;  // config.json records the run's threads; here the window keeps a core
        RetrainData data = loadRetrainData(dir);
        retrainer_ = std::make_unique<Retrainer>(std::move(models), std::move(data), c);
        loadedAlpha_ = retrainer_->loadedAlpha();
        ready_ = true;
        setStatus("ready");
    } catch (const std::exception& e) {
        failed_ = true;
        busy_ = false;
        setStatus(std::string("alpha retraining unavailable: ") + e.what());
        return;
    }
    while (true) {
        std::pair<double, int> job;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            busy_ = pending_.has_value();
            wake_.wait(lock, [&] { return quit_ || pending_.has_value(); });
            if (quit_) return;
            job = *pending_;
            pending_.reset();
            cancel_ = false;
            busy_ = true;
        }
        // Plain variables, not a structured binding: clang 14 cannot capture those in a lambda.
        const double alpha = job.first;
        const int epochs = job.second;
        RetrainHooks h;
        h.threads = threads_;
        h.cancel = &cancel_;
        h.onSnapshot = [&](const RetrainSnapshot& s) {
            char text[160];
            std::snprintf(text, sizeof text, "alpha %.2f: %s epoch %d/%d, loss %.4f", alpha, s.stage.c_str(), s.epoch, s.maxEpochs, s.trainLoss);
            setStatus(text);
            if (!s.predictions.empty()) post(RetrainUpdate{alpha, false, s.predictions});
        };
        try {
            setStatus("alpha " + std::to_string(alpha).substr(0, 4) + ": starting");
            RetrainResult r = retrainer_->retrain(alpha, epochs, h);
            if (!r.cancelled) {
                post(RetrainUpdate{alpha, true, std::move(r.predictions)});
                char text[96];
                std::snprintf(text, sizeof text, "alpha %.2f: done (%zu alpha values cached)", alpha, retrainer_->cacheSize());
                setStatus(text);
            }
        } catch (const std::exception& e) {
            setStatus(std::string("retraining failed: ") + e.what());
        }
    }
}

}  // namespace headmotion::gui
