// Worker processes for the commands that spread clips over cores (`mushra --jobs`, `render
// --batch --jobs`): each job is this binary run again (/proc/self/exe) with its own arguments,
// its stdout and stderr piped back. A child asked for progress (childProgressWanted) prints
// lines "progress DONE TOTAL" on stdout, which the parent merges into its one progress line;
// other stdout lines go to `line`; its stderr is kept, and its last line (the one-line error
// of docs/conventions.md when it fails) is in ChildExit. Ctrl-C reaches the children too (the
// same process group); the parent waits for them and reports their exit (130).
#pragma once
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "args.h"

namespace headmotion::cli {

struct ChildExit {
    int code = -1;          // the exit code; 128 + signal when killed; -1: never started
    std::string lastLine;   // the last non-empty line of its stderr (split at '\r' too), or which signal stopped it
};

struct ChildEvents {
    std::function<void(std::size_t job, long done, long total)> progress;  // from "progress DONE TOTAL"
    std::function<void(std::size_t job, const std::string& line)> line;    // any other stdout line
    std::function<void(std::size_t job, const ChildExit& exit)> exited;
};

// Runs `jobs` (each the arguments after the program) in order, at most `parallel` at a time,
// with `env` added to each child's environment. With stopOnFailure, the first job that exits
// non-zero stops the others (SIGTERM) and no more start. Returns every job's exit.
std::vector<ChildExit> runChildren(const std::vector<std::vector<std::string>>& jobs, int parallel, bool stopOnFailure, const ChildEvents& events,
                                   const std::vector<std::pair<std::string, std::string>>& env = {});

// In a child: whether its parent merges progress lines, and one such line.
bool childProgressWanted();
void childProgress(long done, long total);
// The environment of rendering workers: progress lines wanted. llvmpipe keeps its own
// rasteriser threads (one per core, or LP_NUM_THREADS as set): on 2 cores two workers with 2
// threads each rendered the default MUSHRA set in 163 s, with 1 each in 282 s, one process in
// 233-256 s (bench/RESULTS.md).
std::vector<std::pair<std::string, std::string>> workerEnvironment();

// `args`' options again as a command line (every value as given, "--name=value"), in the
// spec's order, leaving out those named in `drop`.
std::vector<std::string> optionsOf(const Args& args, const std::set<std::string>& drop);

// The default of --jobs: std::thread::hardware_concurrency(), at least 1.
int defaultJobs();
// The --jobs option: 1 to 1024, defaultJobs() when absent; UsageError otherwise.
int jobsOption(const Args& args);

}  // namespace headmotion::cli
