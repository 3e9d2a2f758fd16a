#include "alpha_sweep_job.h"

#include <cstdio>
#include <exception>

#include "headmotion/seed.h"

namespace headmotion::gui {

AlphaSweepJob::AlphaSweepJob(const std::string& dir, int threads, const std::vector<std::string>& audio, std::optional<LocalCcaFit> fit)
    : threads_(threads), fit_(fit) {
    worker_ = std::thread([this, dir, audio] { run(dir, audio); });
}

AlphaSweepJob::~AlphaSweepJob() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        quit_ = true;
        cancel_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
}

void AlphaSweepJob::setStatus(const std::string& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = s;
}

std::string AlphaSweepJob::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

void AlphaSweepJob::post(AlphaSweepUpdate u) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_ != alphaKey(u.alpha)) return;  // a snapshot of a run no longer wanted
    update_ = std::move(u);
}

std::optional<AlphaSweepUpdate> AlphaSweepJob::poll() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<AlphaSweepUpdate> u;
    u.swap(update_);
    return u;
}

std::string AlphaSweepJob::startsFrom() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return startsFrom_;
}

AlphaBudget AlphaSweepJob::budget() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return budget_;
}

AlphaSweepJobProgress AlphaSweepJob::progress() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return progress_;
}

void AlphaSweepJob::addKnown(const AlphaResult* r, const std::string& source) { known_[alphaKey(r->alpha)] = {r, source}; }

std::optional<AlphaSweepUpdate> AlphaSweepJob::knownUpdate(long key) const {
    auto it = known_.find(key);
    if (it == known_.end() || !sweep_) return std::nullopt;
    const AlphaResult& r = *it->second.first;
    AlphaSweepUpdate u;
    u.alpha = r.alpha;
    u.final = true;
    u.result = &r;
    u.split = split_;
    u.take = take_;
    const std::vector<Eigen::Index> rows = sweep_->rowsOf(split_, take_);
    for (const auto& [system, m] : r.predictions[std::size_t(split_)]) {
        Eigen::MatrixXf shown(3, Eigen::Index(rows.size()));
        for (std::size_t c = 0; c < rows.size(); ++c) shown.col(Eigen::Index(c)) = m.col(rows[c]);
        u.predictions[system] = std::move(shown);
    }
    return u;
}

void AlphaSweepJob::show(int split, int take) {
    std::lock_guard<std::mutex> lock(mutex_);
    split_ = split;
    take_ = take;
    if (!ready_) return;
    const auto takes = sweep_->folder().takesIn(split);
    if (take_ < 0 && !takes.empty()) take_ = takes.front();
    if (current_) {
        auto it = known_.find(*current_);
        if (it != known_.end() && it->second.second != "experiment") update_ = knownUpdate(*current_);
    }
}

std::vector<AlphaPoint> AlphaSweepJob::points() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<AlphaPoint> out;
    if (!ready_) return out;
    const int take = sweep_->folder().takesIn(split_).size() > 1 ? take_ : -1;
    for (const auto& [key, entry] : known_) {
        AlphaPoint p;
        p.alpha = entry.first->alpha;
        p.source = entry.second;
        p.threads = entry.first->threads;
        if (const Table2Row* r = entry.first->score("cccae", split_, take)) p.cccae = *r;
        if (const Table2Row* r = entry.first->score("cccae_pf", split_, take)) p.cccaePf = *r;
        out.push_back(p);
    }
    return out;
}

void AlphaSweepJob::cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pending_ && !progress_.active) return;
    const double stopped = progress_.active ? progress_.alpha : *pending_;
    pending_.reset();
    cancel_ = true;
    progress_ = AlphaSweepJobProgress{};
    status_ = "alpha " + alphaText(stopped) + ": retraining cancelled, nothing of it kept";
}

void AlphaSweepJob::request(double alpha) {
    std::lock_guard<std::mutex> lock(mutex_);
    const long key = alphaKey(alpha);
    current_ = key;
    if (ready_) {
        if (auto u = knownUpdate(key)) {
            pending_.reset();
            cancel_ = true;  // a retrain for another alpha is no longer wanted
            update_ = std::move(u);
            status_ = "alpha " + alphaText(alpha) + ": " + known_.at(key).second + " result";
            return;
        }
    }
    pending_ = alpha;
    cancel_ = true;
    busy_ = true;
    // From now on the panel shows this alpha's state, not a run being stopped.
    progress_ = AlphaSweepJobProgress{};
    if (ready_) status_ = "alpha " + alphaText(alpha) + ": starting";
    wake_.notify_all();
}

void AlphaSweepJob::run(std::string dir, std::vector<std::string> audio) {
    try {
        ExperimentFolder folder = openExperimentFolder(dir);
        // The experiment's own alpha: its predictions and table2 rows, as a result like the others.
        auto own = std::make_unique<AlphaResult>();
        own->alpha = folder.config.cccae.alpha;
        own->threads = folder.config.threads;
        own->startedFrom = "the experiment";
        for (int s = 0; s < kSplitCount; ++s)
            if (folder.hasSplit(s))
                for (const std::string& system : folder.predictedSystems(s))
                    if (system == "cccae" || system == "cccae_pf") own->predictions[std::size_t(s)][system] = folder.prediction(system, s).rotvec.cast<float>();
        const LocalCcaFit scoredUnder = folder.config.metrics.fit;
        for (const Table2Row& r : folder.table2())
            if (r.system == "cccae" || r.system == "cccae_pf") own->scores.push_back(r);
        auto sweep = std::make_unique<AlphaSweep>(std::move(folder), threads_, audio, fit_);
        if (sweep->metrics().fit != scoredUnder) own->scores = sweep->score(own->predictions);
        std::lock_guard<std::mutex> lock(mutex_);
        sweep_ = std::move(sweep);
        experimentEntry_ = std::move(own);
        for (const AlphaResult* r : sweep_->results()) addKnown(r, "saved");
        if (!known_.count(alphaKey(experimentEntry_->alpha))) addKnown(experimentEntry_.get(), "experiment");
        startsFrom_ = sweep_->startsFrom();
        budget_ = sweep_->budget();
        loadedAlpha_ = sweep_->experimentAlpha();
        const auto takes = sweep_->folder().takesIn(split_);
        if (take_ < 0 && !takes.empty()) take_ = takes.front();
        status_ = "ready: each alpha starts from " + startsFrom_;
        ready_ = true;
    } catch (const std::exception& e) {
        failed_ = true;
        busy_ = false;
        setStatus(std::string("alpha retraining unavailable: ") + e.what());
        return;
    }
    while (true) {
        double alpha = 0;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            busy_ = pending_.has_value();
            wake_.wait(lock, [&] { return quit_ || pending_.has_value(); });
            if (quit_) return;
            alpha = *pending_;
            pending_.reset();
            cancel_ = false;
            busy_ = true;
            if (auto u = knownUpdate(alphaKey(alpha))) {  // asked before the folder was open
                update_ = std::move(u);
                status_ = "alpha " + alphaText(alpha) + ": " + known_.at(alphaKey(alpha)).second + " result";
                continue;
            }
            progress_ = AlphaSweepJobProgress{};
            progress_.active = true;
            progress_.alpha = alpha;
            status_ = "alpha " + alphaText(alpha) + ": starting from " + startsFrom_;
        }
        AlphaSweepHooks h;
        h.cancel = &cancel_;
        h.onProgress = [&](const AlphaProgress& p) {
            std::lock_guard<std::mutex> lock(mutex_);
            if (current_ != alphaKey(alpha)) return;  // cancelled: its progress would stand under the new alpha
            progress_.stage = p.stage;
            progress_.epoch = p.epoch;
            progress_.maxEpochs = p.maxEpochs;
            progress_.fraction = p.fraction;
            progress_.secondsLeft = p.secondsLeft;
            status_ = p.line;
        };
        h.onEpoch = [&](const nn::EpochReport& report, const CccaeState& state) {
            if (state.stage != "regression" || report.modelName.rfind("pretrain", 0) == 0) return;
            int split = kTest, take = -1;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                split = split_;
                take = take_;
            }
            AlphaSweepUpdate u;
            u.alpha = alpha;
            u.split = split;
            u.take = take;
            u.predictions = sweep_->predict(state, split, take);
            post(std::move(u));
        };
        try {
            const AlphaResult* r = sweep_->result(alpha, h);
            std::lock_guard<std::mutex> lock(mutex_);
            progress_.active = false;
            if (r) {
                addKnown(r, r->saved ? "saved" : "trained");
                if (current_ == alphaKey(alpha)) update_ = knownUpdate(alphaKey(alpha));
                char text[160];
                std::snprintf(text, sizeof text, "alpha %s: done in %.0f s, saved (%zu alpha values so far)", alphaText(alpha).c_str(), r->seconds,
                              known_.size());
                status_ = text;
            }
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            progress_.active = false;
            status_ = std::string("retraining failed: ") + e.what();
        }
    }
}

}  // namespace headmotion::gui
