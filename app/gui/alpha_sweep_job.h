// The alpha slider's worker: opens the experiment's alpha sweep (core/alpha_sweep.h: models,
// pre-trained autoencoder, take audio, every saved DIR/alpha/<alpha>/) in a thread, then trains
// each requested alpha there, newest request first (a running one is cancelled between batches
// when another comes; nothing of it is kept). Every alpha starts from the pre-trained
// autoencoder with the experiment's epoch budget: no warm start, so an alpha gives the same
// result whatever was visited before, and it is saved to DIR/alpha/<alpha>/ for the next open.
// An alpha that is saved, trained in this session, or the experiment's own (its predictions and
// table2 rows) is answered at once on the calling thread. The window polls every frame.
// Every score is under the local-CCA fit the window runs at (`fit`, --local-cca-fit; else the
// experiment's): a saved alpha or the experiment's own rows scored under another are rescored.
//
//   AlphaSweepJob job("out/experiment", 1);          // 1 thread: the other core draws the window
//   job.show(kTest, 2);                           // predictions and scores of take 2 of the test split
//   job.request(0.5);
//   if (auto u = job.poll()) ...                  // per-epoch snapshots, then the final result
//   for (const AlphaPoint& p : job.points()) ...  // every alpha so far: scores for the shown split/take
//   job.startsFrom(), job.budget().describe()     // what a retrain starts from, for how many epochs
//   job.progress()                                // fraction of the budget and time left
#pragma once
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "headmotion/alpha_sweep.h"

namespace headmotion::gui {

struct AlphaSweepUpdate {
    double alpha = 0;
    bool final = false;  // the finished (or saved) result; else an epoch's snapshot
    int split = kTest, take = -1;  // what the predictions are of (the show() in force)
    std::map<std::string, Eigen::MatrixXf> predictions;  // "cccae", "cccae_pf": the shown take's rows
    const AlphaResult* result = nullptr;  // final: the whole result, every split (the job keeps it)
};

// One alpha trained so far, scored on the shown split and take (Table 2's numbers, scorePrediction:
// the per-take row for a split of several takes, else the pooled one).
struct AlphaPoint {
    double alpha = 0;
    std::string source;                 // "experiment", "saved" (DIR/alpha/<alpha>/), "trained" (this session)
    int threads = 0;                    // trained with (the results do not depend on it)
    std::optional<Table2Row> cccae, cccaePf;
};

struct AlphaSweepJobProgress {
    bool active = false;                // training now
    double alpha = 0;
    std::string stage;                  // "pre-training", "CCCAE", "regression"
    int epoch = 0, maxEpochs = 0;       // within the current model
    double fraction = 0;                // of the alpha's epoch budget
    double secondsLeft = -1;            // an upper bound (early stopping ends sooner); < 0 unknown
};

class AlphaSweepJob {
public:
    // Starts opening `dir`'s sweep in the worker; `audio` overrides the takes' recorded audio
    // (index = take, "" = as recorded); `fit` the local-CCA fit to score under (AlphaSweep).
    explicit AlphaSweepJob(const std::string& dir, int threads = 1, const std::vector<std::string>& audio = {},
                           std::optional<LocalCcaFit> fit = std::nullopt);
    ~AlphaSweepJob();

    // The split and take the updates' predictions and the points' scores are for (-1: the
    // split's first take). Re-posts the current alpha's result for it when that is not the
    // experiment's own.
    void show(int split, int take);
    // Trains `alpha` (or answers it at once when known). A run for another alpha is cancelled:
    // its snapshots and progress are dropped from then on, never reported under the new one.
    void request(double alpha);
    // Stops the running (or waiting) retrain; nothing of it is kept or reported, and the status
    // says it was cancelled. The alpha last asked for stays the one shown.
    void cancel();
    // The window's epochs field is gone from the model: every alpha has the experiment's budget
    // (budget()); the argument is ignored.
    void request(double alpha, int /*epochs*/) { request(alpha); }
    std::optional<AlphaSweepUpdate> poll();  // the newest update since the last poll

    std::string status() const;           // "loading", "ready", "alpha 0.5: M_cccae epoch 3/20 ... left", an error
    bool ready() const { return ready_; }
    bool busy() const { return busy_; }   // loading, training or a request waiting
    bool failed() const { return failed_; }
    double loadedAlpha() const { return loadedAlpha_; }   // the experiment's own alpha

    std::vector<AlphaPoint> points() const;  // by alpha
    std::string startsFrom() const;          // "the pre-trained autoencoder (models/pretrained.hmm)"
    AlphaBudget budget() const;              // the epochs an alpha may take
    AlphaSweepJobProgress progress() const;

private:
    void run(std::string dir, std::vector<std::string> audio);
    void post(AlphaSweepUpdate u);
    void setStatus(const std::string& s);
    // Under mutex_: the final update of a known alpha for the shown split/take.
    std::optional<AlphaSweepUpdate> knownUpdate(long key) const;
    void addKnown(const AlphaResult* r, const std::string& source);

    int threads_;
    std::optional<LocalCcaFit> fit_;
    std::unique_ptr<AlphaSweep> sweep_;            // the worker's (read-only for others once ready)
    std::unique_ptr<AlphaResult> experimentEntry_; // the experiment's own alpha, from its folder
    std::thread worker_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::optional<double> pending_;
    std::optional<AlphaSweepUpdate> update_;
    std::map<long, std::pair<const AlphaResult*, std::string>> known_;  // alphaKey → result, source
    std::optional<long> current_;                  // the alpha last asked for
    int split_ = kTest, take_ = -1;
    std::string startsFrom_;
    AlphaBudget budget_;
    AlphaSweepJobProgress progress_;
    std::string status_ = "loading the models";
    std::atomic<bool> cancel_{false}, quit_{false}, ready_{false}, failed_{false}, busy_{true};
    std::atomic<double> loadedAlpha_{0};
};

}  // namespace headmotion::gui
