// The experiment folder that `headmotion experiment --out DIR` writes, and the only code that
// knows its layout: every reader (the viewer, retraining and the alpha sweep, MUSHRA, render,
// scripts through the CLI) opens it here.
//
//   DIR/config.json                  every setting, plus "data": command line, split, takes,
//                                    and the pieces (where each split's stretch lies in a take)
//   DIR/groundtruth_<split>.csv      time,rx,ry,rz,speaking,take (motion_csv.h; time in the take)
//   DIR/predictions/<system>_<split>.csv   the same columns, one file per system (systems.h)
//   DIR/table1.csv, table2.csv, sd.csv, chance.csv, report.md, figures/*.png, log.txt
//   DIR/models/                      the trained models (models.h)
//   DIR/alpha/<alpha>/               one alpha of the sweep (alpha_sweep.h); DIR/alpha_sweep.csv,
//                                    figures/alpha_sweep.{pdf,svg,png}, alpha_sweep_log.txt (the last sweep's log)
//
//   ExperimentFolder e = openExperimentFolder("out/experiment");  // InputError naming what is missing
//   for (int take : e.takesIn(kTest)) {
//       MotionTrack truth = rowsOfTake(e.truth(kTest), take);         // take-local times
//       std::string audio = e.takes[take].audio;
//   }
//
// A split's CSV lists its pieces in the order config.json does; the rows of a piece are its
// frames at 100 Hz from the piece's start in its take. The reader takes each row's time from
// the pieces (so folders written before the time column was take-local open as well) and
// checks the row count and takes against them. A folder without the "data" record gives an
// InputError naming config.json and what is missing.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "headmotion/config.h"
#include "headmotion/motion_csv.h"
#include "headmotion/result_rows.h"
#include "headmotion/run_spec.h"

namespace headmotion {

// One contiguous stretch of a take that belongs to a split.
struct ExperimentPiece {
    int split = 0, take = 0;
    Eigen::Index start = 0, frames = 0;  // 100 Hz frames in the take
    int fold = 0;                        // kfold: the fold (1..K) whose models predicted it
                                         // (config.json "fold"; 0 and absent otherwise)
    double startSeconds() const;
    double endSeconds() const;
};

// The file names inside a folder (nothing is read).
struct ExperimentPaths {
    std::string dir;
    std::string config() const;
    std::string log() const;
    std::string truth(int split) const;
    std::string predictionsDir() const;
    std::string prediction(const std::string& system, int split) const;
    std::string table1() const;
    std::string table2() const;
    std::string sd() const;
    std::string chance() const;
    std::string lag() const;       // the training split's lag analysis (lag.h)
    std::string report() const;
    std::string figuresDir() const;
    std::string models() const;
    std::string alphaRoot() const;
    std::string alphaDir(double alpha) const;  // alpha/<alpha, thousandths, trailing zeros dropped>
    std::string alphaSweep() const;
    std::string alphaSweepLog() const;
};
// "0.25", "1", "0.125": an alpha as its folder is named.
std::string alphaText(double alpha);

// What config.json records about a run (its "data" object and the settings).
struct ExperimentRecord {
    ExperimentConfig config;
    std::string commandLine, split;
    std::vector<TakeSpec> takes;           // absolute paths
    std::vector<ExperimentPiece> pieces;   // by split, then in the order the CSVs list them
    std::vector<int> takesIn(int split) const;  // in order
    bool hasSplit(int split) const;
    Eigen::Index frames(int split) const;
    // The rows of a split's CSV (its pieces in order) that belong to `take`.
    std::vector<Eigen::Index> rowsOf(int split, int take) const;
    // kfold (experiment.h): the folds of a split's pieces, ascending (empty for other splits), and
    // the rows of the split's CSV that fold `fold` tested.
    std::vector<int> foldsIn(int split) const;
    std::vector<Eigen::Index> rowsOfFold(int split, int fold) const;
};
// config.json: every setting, then "data" (command_line, split, takes, pieces).
std::string recordJson(const ExperimentRecord& record);

struct ExperimentFolder : ExperimentRecord {
    ExperimentPaths paths;
    // A split's ground truth / a system's predictions, every piece, take-local times.
    MotionTrack truth(int split) const;
    MotionTrack prediction(const std::string& system, int split) const;
    // The systems with a predictions file for `split`, registry order first.
    std::vector<std::string> predictedSystems(int split) const;
    // table2.csv as written (take = -1 for the pooled rows).
    std::vector<Table2Row> table2() const;
};
ExperimentFolder openExperimentFolder(const std::string& dir);
// kfold: fold k's own complete experiment folder, DIR/folds/fold<k> (experiment.h); and back: DIR
// for a folder DIR/folds/fold<k> whose DIR is an experiment folder, "" for any other.
std::string foldFolder(const std::string& dir, int fold);
std::string pooledFolderOf(const std::string& foldDir);

// Puts a finished folder `tmp` in place as `out`: an existing `out` is moved aside and removed
// only once `tmp` is renamed (put back if that fails). InputError naming `out` on failure.
void publishFolder(const std::string& tmp, const std::string& out);

// How a staged folder goes into place.
//   Replace  the run writes a whole folder: publish() puts it in place of any earlier `out`.
//   Keep     the run adds to an existing folder `out` (the alpha sweep): publish() merges the
//            staged tree into it (a staged file replaces its namesake, a staged folder merges into
//            its namesake, or is moved in whole where `out` has none) and publish(entry) puts one
//            entry in place at once, a folder replacing its namesake whole. Everything of `out`
//            the run did not write stays as it was.
enum class Staging { Replace, Keep };

// A results folder built beside its target, `<out>.tmp-<pid>` (Keep: inside it,
// `<out>/.tmp-keep-<pid>-<n>`), made fresh and empty with any missing parents (Keep: InputError
// unless `out` is a folder), and put in place by publish().
// Destroyed unpublished (a failed or cancelled run) it removes itself and the parents it had to
// make, so a failed run leaves the disk as it found it and any earlier `out` untouched (Keep: but
// for the entries publish(entry) already put in place).
class StagedFolder {
public:
    explicit StagedFolder(const std::string& out, Staging staging = Staging::Replace);
    ~StagedFolder();
    StagedFolder(const StagedFolder&) = delete;
    StagedFolder& operator=(const StagedFolder&) = delete;
    const std::string& path() const { return tmp_; }
    const std::string& out() const { return out_; }
    void publish();
    // Keep only: path()/`entry` (relative, e.g. "alpha/0.5") to `out`/`entry` now, replacing a
    // namesake whole (publishFolder for a folder). InputError when it cannot be moved.
    void publish(const std::string& entry);

private:
    std::string out_, tmp_, createdParent_;
    Staging staging_;
    bool published_ = false;
};

}  // namespace headmotion
