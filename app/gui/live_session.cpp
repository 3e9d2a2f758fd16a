#include "live_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "compose.h"
#include "headmotion/audio.h"
#include "headmotion/config.h"
#include "headmotion/error.h"
#include "headmotion/frame_rate.h"
#include "headmotion/motion.h"
#include "headmotion/models.h"
#include "headmotion/motion_csv.h"
#include "headmotion/streaming.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"
#include "headmotion/vad.h"

namespace headmotion::gui {
namespace fs = std::filesystem;

static_assert(LiveOptions{}.lookahead == kPaperLookahead);

namespace {

// The heads show this much of each system's newest motion (the timeline's span while live).
constexpr double kShownSeconds = 5.0;
// Block capture times kept for the latency (far more than any frame waits).
constexpr std::size_t kBlockTimesKept = 4096;
// Latency percentiles over at most the last this many frames on screen.
constexpr std::size_t kPercentileFrames = 20000;

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    const std::size_t at = std::min(v.size() - 1, std::size_t(q * double(v.size())));
    std::nth_element(v.begin(), v.begin() + long(at), v.end());
    return v[at];
}

}  // namespace

void RunningLoudLevel::push(double db) {
    low_.push(db);
    // low_ holds the k + 1 smallest with k = min(n - 1, floor(0.98 n)), so its top is the statistic.
    const std::size_t n = low_.size() + high_.size();
    const std::size_t keep = std::min(n - 1, std::size_t(render::kJawLoudFraction * double(n))) + 1;
    if (!high_.empty() && low_.top() > high_.top()) {
        high_.push(low_.top());
        low_.pop();
        low_.push(high_.top());
        high_.pop();
    }
    while (low_.size() > keep) {
        high_.push(low_.top());
        low_.pop();
    }
    while (low_.size() < keep && !high_.empty()) {
        low_.push(high_.top());
        high_.pop();
    }
}

double RunningLoudLevel::level() const { return low_.empty() ? render::kJawFloorDb : std::max(low_.top(), render::kJawFloorDb); }

struct LiveSession::Group {
    std::vector<std::string> ids;
    std::unique_ptr<MotionStream> stream;
    std::vector<std::vector<float>> rows;  // per system: rx, ry, rz of every frame so far
    long frames = 0;
};

LiveSession::LiveSession(std::unique_ptr<CaptureSource> source, const std::string& modelsDir, const LiveOptions& options)
    : source_(std::move(source)), options_(options), models_(std::make_unique<ModelSet>(loadModels(modelsDir))) {
    std::vector<std::string> raw;
    for (const char* id : {"mfcc", "cccae"})
        if (models_->regressors.count(id)) raw.push_back(id);
    if (raw.empty()) failInput(modelsDir, "", "no M_MFCC or M_CCCAE regressor to drive the heads");
    std::vector<std::vector<std::string>> sets{raw};
    if (options_.postfilter && models_->hasPostfilter) {
        std::vector<std::string> pf;
        for (const std::string& id : raw) pf.push_back(id + "_pf");
        sets.push_back(pf);  // a stream of its own: the 49-frame window delays these heads only
    }
    for (const auto& ids : sets) {
        auto g = std::make_unique<Group>();
        g->ids = ids;
        StreamOptions so;
        so.systems = ids;
        so.lookahead = options_.lookahead;
        g->stream = std::make_unique<MotionStream>(*models_, source_->rate(), so);
        g->rows.resize(ids.size());
        groups_.push_back(std::move(g));
    }
}

LiveSession::~LiveSession() = default;

std::vector<std::string> LiveSession::systems() const {
    std::vector<std::string> ids;
    for (const auto& g : groups_) ids.insert(ids.end(), g->ids.begin(), g->ids.end());
    return ids;
}

void LiveSession::onFrames(Group& g, const std::vector<StreamFrame>& frames) {
    for (const StreamFrame& f : frames) {
        for (std::size_t s = 0; s < g.ids.size(); ++s) g.rows[s].insert(g.rows[s].end(), f.rotation[s].data(), f.rotation[s].data() + 3);
        ++g.frames;
        if (&g == groups_.front().get()) {
            loud_.push(f.energyDb);
            energyDb_.push_back(f.energyDb);
            jaw_.push_back(render::jawFromEnergy(f.energyDb, loud_.level()));
        }
    }
}

double LiveSession::captureTime(long long sample) const {
    if (blockTimes_.empty()) return 0;
    auto it = std::upper_bound(blockTimes_.begin(), blockTimes_.end(), sample, [](long long s, const BlockTime& b) { return s < b.first; });
    const BlockTime& b = it == blockTimes_.begin() ? *it : *std::prev(it);
    return b.captureTime + double(sample - b.first) / source_->rate();
}

void LiveSession::pump(Session& session) {
    if (!built_) {
        session = Session{};
        for (const std::string& id : systems()) {
            SystemTrack t;
            t.id = id;
            t.label = systemLabel(id);
            t.state = "live";
            session.systems.push_back(std::move(t));
        }
        built_ = true;
    }
    CaptureRing& ring = source_->ring();
    while (const CaptureBlock* b = ring.front()) {
        const long long expected = (long long)captured_.size();
        if (b->first > expected) {  // the ring dropped samples: silence keeps the time axis
            const std::vector<float> silence(std::size_t(b->first - expected), 0.0f);
            blockTimes_.push_back({expected, b->captureTime - double(silence.size()) / source_->rate()});
            captured_.insert(captured_.end(), silence.begin(), silence.end());
            for (auto& g : groups_) onFrames(*g, g->stream->push(silence.data(), silence.size()));
            gapSamples_ += (long long)silence.size();
        }
        if (origin_ < 0) origin_ = b->captureTime - double(b->first) / source_->rate();
        blockTimes_.push_back({b->first, b->captureTime});
        if (blockTimes_.size() > kBlockTimesKept) blockTimes_.pop_front();
        captured_.insert(captured_.end(), b->samples, b->samples + b->count);
        for (auto& g : groups_) onFrames(*g, g->stream->push(b->samples, b->count));
        ring.pop();
    }
    if (!flushed_ && source_->finished() && !ring.front()) {
        for (auto& g : groups_) onFrames(*g, g->stream->flush());
        flushed_ = true;
    }
    // The heads' tracks: the newest kShownSeconds of each system.
    std::size_t k = 0;
    for (const auto& g : groups_)
        for (std::size_t s = 0; s < g->ids.size(); ++s, ++k) {
            SystemTrack& t = session.systems[k];
            const long n = std::min<long>(g->frames, long(kShownSeconds * kFrameRate));
            if (n == 0 || (t.clip.rows() > 0 && long(std::lround(t.clip.end() * kFrameRate)) == g->frames)) continue;
            std::vector<double> times(static_cast<std::size_t>(n));
            Eigen::Matrix3Xd rot(3, n);
            for (long i = 0; i < n; ++i) {
                const long frame = g->frames - n + i;
                times[std::size_t(i)] = double(frame) / kFrameRate;
                for (int c = 0; c < 3; ++c) rot(c, i) = g->rows[s][std::size_t(frame * 3 + c)];
            }
            t.clip = render::motionClip(t.label, times, rot);
        }
    session.jaw = jaw_;
    const double newest = shownTime();
    session.start = std::max(0.0, newest - kShownSeconds);
    session.end = std::max(newest + 1.0 / kFrameRate, session.start + kShownSeconds);
}

double LiveSession::shownTime() const {
    const long n = groups_.front()->frames;
    return n > 0 ? double(n - 1) / kFrameRate : 0.0;
}

void LiveSession::presented(double now, const std::vector<std::pair<std::string, glm::vec3>>& poses) {
    const Group& g = *groups_.front();
    if (g.frames == 0) return;
    const long frame = g.frames - 1;
    ++windowFrames_;
    if (firstPresent_ < 0) firstPresent_ = now;
    lastPresent_ = now;
    if (!shown_.empty() && shown_.back().frame == frame) return;  // still on screen: presented once, when it came
    const long long total = (long long)captured_.size();
    const long long needs = std::clamp<long long>(g.stream->frameDependsOnInputBefore(frame), 1, std::max<long long>(1, total));
    const long long own = std::clamp<long long>((long long)std::llround(double(frame) * source_->rate() / kFrameRate), 0, std::max<long long>(0, total - 1));
    Shown s;
    s.present = now;
    s.latency = now - captureTime(needs - 1);
    s.lag = now - captureTime(own);
    s.frame = frame;
    const std::vector<std::string> ids = systems();
    s.poses.assign(ids.size() * 3, std::nanf(""));
    for (const auto& [id, rotvec] : poses) {
        const auto at = std::find(ids.begin(), ids.end(), id);
        if (at == ids.end()) continue;
        for (int c = 0; c < 3; ++c) s.poses[std::size_t(at - ids.begin()) * 3 + std::size_t(c)] = rotvec[c];
    }
    shown_.push_back(std::move(s));
}

LiveStats LiveSession::stats() const {
    LiveStats st;
    st.overruns = source_->overruns();
    st.underruns = source_->underruns();
    st.framesShown = windowFrames_;
    st.motionFramesShown = long(shown_.size());
    st.motionFrames = groups_.front()->frames;
    st.lookaheadSeconds = groups_.front()->stream->delays().totalSeconds();
    if (shown_.empty()) return st;
    st.seconds = lastPresent_ - firstPresent_;
    st.framesPerSecond = st.seconds > 0 ? double(windowFrames_ - 1) / st.seconds : 0;
    st.latency = shown_.back().latency;
    st.lag = shown_.back().lag;
    std::vector<double> l;
    for (std::size_t i = shown_.size() > kPercentileFrames ? shown_.size() - kPercentileFrames : 0; i < shown_.size(); ++i) l.push_back(shown_[i].latency);
    st.p50 = percentile(l, 0.50);
    st.p95 = percentile(l, 0.95);
    st.p99 = percentile(l, 0.99);
    return st;
}

void LiveSession::save(const std::string& dir) const {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) failInput(dir, "", "cannot make the folder: " + ec.message());
    Signal audio;
    audio.rate = source_->rate();
    audio.channels = 1;
    audio.samples = captured_;
    writeWav((fs::path(dir) / "audio.wav").string(), audio, true);  // float: the samples as the stream saw them
    const VadConfig vad = vadOfConfig(models_->configJson, "models/config");
    const std::vector<uint8_t> speaking = audio.samples.empty() ? std::vector<uint8_t>{} : voiceActivity(resample(audio, kAnalysisRate), vad);
    for (const auto& g : groups_)
        for (std::size_t s = 0; s < g->ids.size(); ++s) {
            Eigen::Matrix3Xd rot(3, g->frames);
            for (long i = 0; i < g->frames; ++i)
                for (int c = 0; c < 3; ++c) rot(c, i) = g->rows[s][std::size_t(i * 3 + c)];
            writeMotionCsv((fs::path(dir) / (g->ids[s] + ".csv")).string(), predictedTrack(std::move(rot), speaking));
        }
    const double origin = origin_;
    writeFileAtomically((fs::path(dir) / "frames.csv").string(), [&](std::ostream& out) {
        out << "present_s,frame,latency_s,lag_s";
        for (const std::string& id : systems()) out << "," << id << "_rx," << id << "_ry," << id << "_rz";
        out << "\n";
        char line[128];
        for (const Shown& s : shown_) {
            std::snprintf(line, sizeof line, "%.6f,%ld,%.6f,%.6f", s.present - origin, s.frame, s.latency, s.lag);
            out << line;
            for (float v : s.poses) {
                std::snprintf(line, sizeof line, ",%.9g", double(v));
                out << line;
            }
            out << "\n";
        }
    });
}

}  // namespace headmotion::gui
