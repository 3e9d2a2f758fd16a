#include "app_state.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <thread>

#include "headmotion/config.h"
#include "headmotion/error.h"

namespace headmotion::gui {

namespace fs = std::filesystem;

void AppState::report(const std::string& message) {
    std::fprintf(stderr, "headmotion-gui: %s\n", message.c_str());
    errors.push_back(message);
    if (errors.size() > 20) errors.erase(errors.begin());
}

void AppState::resetClock() {
    clock = openPlaybackClock(session.start, session.end, session.hasAudio() ? &session.audio.original : nullptr, clockNotice);
    clock->seek(session.start);
    loop = false;
    loopFrom = loopTo = session.start;
    if (autoplay) clock->play();
}

void AppState::applyLoop() {
    if (loop && loopTo > loopFrom) clock->setLoop(loopFrom, loopTo);
    else clock->setLoop(session.start, session.end);
}

void AppState::showSplit(int split, int take) {
    if (session.folder.empty()) return;
    try {
        Session next = loadExperiment(session.folder, audioOption, split, take, localCcaFit);
        for (SystemTrack& sys : next.systems)  // keep what the user hid
            for (const SystemTrack& old : session.systems)
                if (old.id == sys.id) sys.visible = old.visible;
        session = std::move(next);
        warnings = session.warnings;
        resetClock();
        if (alphaSweep) alphaSweep->show(session.split, session.take);
    } catch (const std::exception& e) {
        report(e.what());
    }
}

void AppState::openExperiment(const std::string& dir) {
    try {
        session = loadExperiment(dir, audioOption, kTest, -1, localCcaFit);
        folderBox = dir;
        warnings = session.warnings;
        resetClock();
    } catch (const std::exception& e) {
        report(e.what());
        return;
    }
    alphaSweep.reset();
    alpha.requested = -1;
    if (fs::is_directory(fs::path(dir) / "models")) {
        alphaSweep = std::make_unique<AlphaSweepJob>(dir, alphaSweepThreads);
        alphaSweep->show(session.split, session.take);
        try {
            const fs::path config = fs::path(dir) / "config.json";
            if (fs::exists(config)) alpha.alpha = float(loadConfig(config.string()).cccae.alpha);
        } catch (const std::exception&) {
            // The worker reports a bad config.
        }
    }
}

void AppState::runExperiment() {
    try {
        if (take.audio.empty() || take.motion.empty()) throw UsageError("run experiment: give the take's audio and motion (or drop them on the window)");
        ExperimentOptions o;
        o.takes = {TakeSpec{take.audio, take.motion, ""}};
        o.split = parseSplit(take.split);
        ExperimentConfig c = take.configPath.empty() ? ExperimentConfig{} : loadConfig(take.configPath);
        if (take.quick) c = quickConfig(c);
        c.quick = take.quick;
        // Leave a core to the window (llvmpipe draws on the CPU): all but one for training.
        if (c.threads <= 0) c.threads = std::max(1, int(std::thread::hardware_concurrency()) - 1);
        o.config = c;
        o.outDir = take.outDir;
        o.commandLine = "headmotion-gui --take " + take.audio + ":" + take.motion + " --out " + take.outDir + (take.quick ? " --quick" : "");
        if (experiment.busy()) throw UsageError("an experiment is already running");
        errors.clear();
        warnings.clear();
        if (!experiment.start(std::move(o))) report("an experiment is already running");
    } catch (const std::exception& e) {
        report(e.what());
    }
}

void AppState::dropped(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (fs::is_directory(path)) openExperiment(path);
    else if (ext == ".wav" || ext == ".flac" || ext == ".ogg" || ext == ".aiff" || ext == ".aif") take.audio = path;
    else if (ext == ".bvh") take.motion = path;
    else if (ext == ".csv") {
        try {
            addMotion(session, fs::path(path).stem().string(), path);
            computeMetrics(session);
            if (session.systems.size() == 1) resetClock();
        } catch (const std::exception& e) {
            report(e.what());
        }
    } else {
        report(path + ": not an audio file, a BVH, a motion CSV or an experiment folder");
    }
}

void AppState::requestAlpha() {
    if (!alphaSweep || alphaSweep->failed()) return;
    if (alpha.alpha == alpha.requested) return;
    alpha.requested = alpha.alpha;
    alphaSweep->request(alpha.alpha);  // every alpha gets the experiment's own budget
}

void AppState::update() {
    if (auto done = experiment.takeOutcome()) {
        if (done->ok) openExperiment(done->folder);
        else report(done->message);
        warnings.insert(warnings.end(), done->warnings.begin(), done->warnings.end());
    }
    if (!alphaSweep) return;
    if (auto u = alphaSweep->poll()) {
        bool changed = false;
        for (SystemTrack& sys : session.systems) {
            auto it = u->predictions.find(sys.id);
            if (it == u->predictions.end()) continue;
            // The update is of the shown take's rows (AlphaSweepJob::show); an older view's is dropped.
            const Eigen::MatrixXf& m = it->second;
            if (u->split != session.split || u->take != session.take) continue;
            const Eigen::Index n = std::min(sys.clip.motion.frames(), m.cols());
            sys.clip.motion.rotvec.leftCols(n) = m.leftCols(n).cast<double>();
            changed = true;
        }
        if (changed && u->result && u->split == session.split && u->take == session.take)
            for (int s = 0; s < kSplitCount; ++s)
                for (const auto& [system, rows] : u->result->predictions[std::size_t(s)]) setOtherPredictions(session, system, s, rows);
        if (changed) computeMetrics(session);  // the plots follow the predictions
    }
}

}  // namespace headmotion::gui
