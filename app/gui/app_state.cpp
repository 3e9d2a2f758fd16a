#include "app_state.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <thread>

#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/seed.h"
#include "headmotion/systems.h"

namespace headmotion::gui {

namespace fs = std::filesystem;

void AppState::report(const std::string& message) {
    std::fprintf(stderr, "headmotion-gui: %s\n", message.c_str());
    errors.push_back(message);
    if (errors.size() > 20) errors.erase(errors.begin());
}

void AppState::resetClock() {
    const std::string before = clockNotice.text;
    clock = openPlaybackClock(session.start, session.end, session.hasAudio() ? &session.audio.original : nullptr, clockNotice);
    // Unprefixed: "headmotion-gui: ..." lines are the window's error reports.
    if (clockNotice.text != before && session.hasAudio()) std::fprintf(stderr, "%s\n", clockNotice.text.c_str());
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
        Session next = loadExperiment(session.folder, audioOption, split, take, localCcaFit, externalSystems);
        for (SystemTrack& sys : next.systems)  // keep what the user hid
            for (const SystemTrack& old : session.systems)
                if (old.id == sys.id) sys.visible = old.visible;
        const bool pooled = session.pooled && split == session.split && next.takes.size() > 1;  // another take, same numbers
        session = std::move(next);
        if (pooled) {
            session.pooled = true;
            computeMetrics(session);
        }
        warnings = session.warnings;
        resetClock();
        if (alphaSweep) alphaSweep->show(session.split, session.take);
    } catch (const std::exception& e) {
        report(e.what());
    }
}

void AppState::openExperiment(const std::string& dir) {
    stopLive();  // the heads go back to the folder's
    try {
        session = loadExperiment(dir, audioOption, kTest, -1, localCcaFit, externalSystems);
        folderBox = dir;
        warnings = session.warnings;
        resetClock();
    } catch (const std::exception& e) {
        report(e.what());
        return;
    }
    alphaSweep.reset();
    alpha.requested = -1;
    alpha.shown = -1;
    if (fs::is_directory(fs::path(dir) / "models")) {
        alphaSweep = std::make_unique<AlphaSweepJob>(dir, alphaSweepThreads, std::vector<std::string>{}, localCcaFit);
        alphaSweep->show(session.split, session.take);
        try {
            const fs::path config = fs::path(dir) / "config.json";
            if (fs::exists(config)) alpha.alpha = alpha.shown = float(loadConfig(config.string()).cccae.alpha);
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
        o.outDir = take.target();
        o.commandLine = "headmotion-gui --take " + take.audio + ":" + take.motion + " --out " + o.outDir + (take.quick ? " --quick" : "");
        if (experiment.busy()) throw UsageError("an experiment is already running");
        errors.clear();
        warnings.clear();
        notice.clear();
        runningInto = o.outDir;
        if (!experiment.start(std::move(o))) report("an experiment is already running");
    } catch (const std::exception& e) {
        report(e.what());
    }
}

namespace {

enum class DropKind { Audio, Bvh, MotionCsv, Folder, Other };

DropKind dropKind(const std::string& path) {
    if (fs::is_directory(path)) return DropKind::Folder;
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".wav" || ext == ".flac" || ext == ".ogg" || ext == ".aiff" || ext == ".aif") return DropKind::Audio;
    if (ext == ".bvh") return DropKind::Bvh;
    if (ext == ".csv") return DropKind::MotionCsv;
    return DropKind::Other;
}

// The one audio file and the one BVH a folder holds (not searched further down), or false.
bool takePairIn(const std::string& dir, std::string& audio, std::string& bvh) {
    std::vector<std::string> audios, bvhs;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (!e.is_regular_file(ec)) continue;
        const DropKind k = dropKind(e.path().string());
        if (k == DropKind::Audio) audios.push_back(e.path().string());
        if (k == DropKind::Bvh) bvhs.push_back(e.path().string());
    }
    if (audios.size() != 1 || bvhs.size() != 1) return false;
    audio = audios[0], bvh = bvhs[0];
    return true;
}

}  // namespace

std::string TakeInputs::target() const {
    if (replace || !fs::exists(outDir)) return outDir;
    for (int k = 2;; ++k) {
        const std::string next = outDir + "-" + std::to_string(k);
        if (!fs::exists(next)) return next;
    }
}

void AppState::dropped(const std::vector<std::string>& paths) {
    stopLive();
    std::string audio, bvh;
    for (const std::string& path : paths) {
        switch (dropKind(path)) {
            case DropKind::Audio: audio = path; break;
            case DropKind::Bvh: bvh = path; break;
            case DropKind::Folder:
                if (fs::exists(fs::path(path) / "config.json") || !takePairIn(path, audio, bvh)) openExperiment(path);
                break;
            case DropKind::MotionCsv:
                try {
                    addMotion(session, fs::path(path).stem().string(), path);
                    computeMetrics(session);
                    if (session.systems.size() == 1) resetClock();
                } catch (const std::exception& e) {
                    report(e.what());
                }
                break;
            case DropKind::Other: report(path + ": not an audio file, a BVH, a motion CSV or an experiment folder"); break;
        }
    }
    if (!audio.empty()) take.audio = audio;
    if (!bvh.empty()) take.motion = bvh;
    if (!audio.empty() && !bvh.empty()) {
        runExperiment();
        if (experiment.busy()) notice = "dropped " + fs::path(audio).filename().string() + " and " + fs::path(bvh).filename().string() +
                                        ": running the experiment into " + runningInto;
    } else if (!audio.empty()) {
        notice = "audio set; the take's motion (.bvh) is missing: drop it or type it, then run experiment";
    } else if (!bvh.empty()) {
        notice = "motion set; the take's audio (.wav) is missing: drop it or type it, then run experiment";
    }
}

void AppState::requestAlpha() {
    if (!alphaSweep || alphaSweep->failed()) return;
    if (alpha.alpha == alpha.requested) return;
    alpha.requested = alpha.alpha;
    alphaSweep->request(alpha.alpha);  // every alpha gets the experiment's own budget
    if (alphaKey(alpha.alpha) == alphaKey(alpha.shown)) return;
    for (SystemTrack& sys : session.systems)
        if (std::find(alphaSystemIds().begin(), alphaSystemIds().end(), sys.id) != alphaSystemIds().end()) {
            sys.scored = false;
            sys.state = "alpha " + alphaText(alpha.alpha) + ": retraining";
        }
}

void AppState::cancelAlpha() {
    if (!alphaSweep) return;
    alpha.alpha = alpha.shown >= 0 ? alpha.shown : float(alphaSweep->loadedAlpha());
    alpha.requested = -1;
    requestAlpha();  // a finished alpha: answered at once
    alphaSweep->cancel();  // then the run it replaced is stopped, and the status says so
}

void AppState::startLive() {
    if (live) return;
    liveControl.on = false;
    liveControl.problem.clear();
    liveControl.saved = false;
    const std::string folder = session.folder;
    if (folder.empty()) {
        liveControl.problem = "live mode needs an experiment's models: --experiment DIR, or open one";
        report(liveControl.problem);
        return;
    }
    try {
        std::unique_ptr<CaptureSource> source;
        if (!liveControl.from.empty()) {
            std::string note;
            source = openFileCapture(liveControl.from, liveControl.play, note);
            if (!note.empty()) warnings.push_back(note);
        } else {
            std::string why;
            source = openMicrophone(liveControl.device, why);
            if (!source) {
                liveControl.problem = "microphone: " + why + "; the viewer stays offline";
                report(liveControl.problem);
                return;
            }
        }
        LiveOptions options;
        options.postfilter = liveControl.postfilter;
        options.lookahead = liveControl.lookahead >= 25 ? LiveOptions{}.lookahead : liveControl.lookahead;
        const std::string device = source->device();
        live = std::make_unique<LiveSession>(std::move(source), (fs::path(folder) / "models").string(), options);
        std::fprintf(stderr, "live: %s\n", device.c_str());
        notice = "live: " + device;
    } catch (const std::exception& e) {
        liveControl.problem = std::string("live: ") + e.what();
        report(liveControl.problem);
        return;
    }
    clock->pause();
    offline = std::move(session);
    session = Session{};
    live->pump(session);
    liveControl.on = true;
}

void AppState::saveLive(const std::string& dir) {
    if (!live || dir.empty()) return;
    try {
        live->save(dir);
        liveControl.saved = true;
        notice = "live take saved into " + dir;
        std::fprintf(stderr, "live: take saved into %s\n", dir.c_str());
    } catch (const std::exception& e) {
        report(e.what());
    }
}

void AppState::stopLive() {
    if (!live) return;
    if (!liveControl.saved) saveLive(liveControl.record);
    const LiveStats st = live->stats();
    std::printf("live: %ld frames on screen in %.1f s (%.1f frames/s), %ld motion frames (%ld came on screen), latency p50 %.1f ms p95 %.1f ms p99 %.1f ms, "
                "look-ahead %.1f ms, %lld overruns, %lld underruns\n",
                st.framesShown, st.seconds, st.framesPerSecond, st.motionFrames, st.motionFramesShown, st.p50 * 1e3, st.p95 * 1e3, st.p99 * 1e3,
                st.lookaheadSeconds * 1e3, st.overruns, st.underruns);
    std::fflush(stdout);
    live.reset();
    session = std::move(offline);
    offline = Session{};
    liveControl.on = false;
}

void AppState::update() {
    if (live) {
        live->pump(session);
        if (live->ended() && !liveControl.saved && !liveControl.record.empty()) saveLive(liveControl.record);
    }
    if (auto done = experiment.takeOutcome()) {
        if (done->ok) openExperiment(done->folder);
        else report(done->message);
        warnings.insert(warnings.end(), done->warnings.begin(), done->warnings.end());
    }
    if (!alphaSweep) return;
    if (auto u = alphaSweep->poll()) {
        if (alpha.requested >= 0 && alphaKey(u->alpha) != alphaKey(alpha.requested)) return;  // not the alpha asked for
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
        if (changed) {
            computeMetrics(session);  // the plots follow the predictions
            if (u->final) alpha.shown = float(u->alpha);
            for (SystemTrack& sys : session.systems)
                if (u->predictions.count(sys.id)) sys.state = u->final ? "" : "alpha " + alphaText(u->alpha) + ", training";
        }
    }
}

}  // namespace headmotion::gui
