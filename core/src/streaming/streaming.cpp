// The offline path run block by block (streaming.h). Exactness comes from computing every value
// with the offline functions themselves, on the few samples or frames it depends on, laid out
// so that the offline edge handling (zeros outside the signal, repeated edge frames) is the same.
#include "headmotion/streaming.h"

#include <omp.h>
#include <samplerate.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "headmotion/error.h"
#include "headmotion/systems.h"

namespace headmotion {

namespace {

void requireFinite(const float* samples, std::size_t count, long offset) {
    for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(samples[i]))
            throw InputError("stream: sample " + std::to_string(offset + long(i)) + " is not a finite number");
}

void requireRate(int rate) {
    if (rate < kMinStreamRate || rate > kMaxStreamRate)
        throw InputError("stream: sample rate " + std::to_string(rate) + " Hz is outside " + std::to_string(kMinStreamRate) +
                         ".." + std::to_string(kMaxStreamRate));
}

// The offline feature functions open an OpenMP team per call; on a stream's few frames a team
// costs more than the work (and spins on a busy machine), so they run on the calling thread.
class OneThread {
public:
    OneThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
    ~OneThread() { omp_set_num_threads(saved_); }
    OneThread(const OneThread&) = delete;
    OneThread& operator=(const OneThread&) = delete;

private:
    int saved_;
};

// libsamplerate's SRC_SINC_BEST_QUALITY filter: coefficient table length and increment (its
// high_qual_coeffs.h); the filter reaches (half length / increment) zero crossings each side.
constexpr double kSincHalfCrossings = 340237.0 / 2381.0;

// Samples [centre - half, centre + half) clipped to [0, n); s holds the samples from `first` on.
double energyDb(const float* s, long first, long n, long centre, long half) {
    double sum = 0.0;
    long count = 0;
    for (long i = std::max(0L, centre - half); i < std::min(n, centre + half); ++i, ++count)
        sum += double(s[i - first]) * s[i - first];
    const double rms = count > 0 ? std::sqrt(sum / count) : 0.0;
    return 20.0 * std::log10(rms + 1e-9);
}

}  // namespace

// ---- AnalysisResampler -----------------------------------------------------------------------------

struct AnalysisResampler::State {
    SRC_STATE* src = nullptr;
    std::vector<float> out;
    double ratio = 1;
    ~State() {
        if (src) src_delete(src);
    }
    // One src_process call into `out`; the frames it used and made.
    SRC_DATA process(const float* in, long count, bool endOfInput) {
        SRC_DATA d{};
        d.data_in = in;
        d.input_frames = count;
        d.data_out = out.data();
        d.output_frames = long(out.size());
        d.src_ratio = ratio;
        d.end_of_input = endOfInput ? 1 : 0;
        if (int err = src_process(src, &d)) throw std::runtime_error(std::string("libsamplerate: ") + src_strerror(err));
        return d;
    }
};

AnalysisResampler::AnalysisResampler(int inputRate) : rate_(inputRate) {
    requireRate(inputRate);
    state_ = std::make_unique<State>();
    if (rate_ != kAnalysisRate) {
        int err = 0;
        state_->src = src_new(SRC_SINC_BEST_QUALITY, 1, &err);
        if (!state_->src) throw std::runtime_error(std::string("libsamplerate: ") + src_strerror(err));
    }
    state_->out.resize(8192);
    state_->ratio = double(kAnalysisRate) / double(rate_);
}

AnalysisResampler::~AnalysisResampler() = default;
AnalysisResampler::AnalysisResampler(AnalysisResampler&&) noexcept = default;
AnalysisResampler& AnalysisResampler::operator=(AnalysisResampler&&) noexcept = default;

double AnalysisResampler::lookaheadSeconds() const {
    if (rate_ == kAnalysisRate) return 0.0;
    // Downsampling stretches the filter to the output's band: its reach is fixed in output
    // samples; upsampling keeps it in input samples.
    return kSincHalfCrossings / double(std::min(rate_, kAnalysisRate));
}

void AnalysisResampler::push(const float* samples, std::size_t count, std::vector<float>& out) {
    if (flushed_) throw std::logic_error("AnalysisResampler::push after flush");
    requireFinite(samples, count, in_);
    if (count == 0) return;
    if (rate_ == kAnalysisRate) {
        out.insert(out.end(), samples, samples + count);
        in_ += long(count);
        out_ += long(count);
        return;
    }
    std::size_t used = 0;
    do {
        const SRC_DATA d = state_->process(samples + used, long(count - used), false);
        used += std::size_t(d.input_frames_used);
        out.insert(out.end(), state_->out.begin(), state_->out.begin() + d.output_frames_gen);
        out_ += d.output_frames_gen;
        if (d.input_frames_used == 0 && d.output_frames_gen == 0) break;
    } while (used < count);
    in_ += long(count);
}

void AnalysisResampler::flush(std::vector<float>& out) {
    if (flushed_) return;
    flushed_ = true;
    if (rate_ == kAnalysisRate) return;
    const long target = long(std::llround(double(in_) * state_->ratio));
    for (;;) {
        // A null data_in makes libsamplerate skip the zero padding of the tail: any pointer.
        static const float none = 0.0f;
        const SRC_DATA d = state_->process(&none, 0, true);
        if (d.output_frames_gen == 0) break;
        const long keep = std::clamp<long>(target - out_, 0, d.output_frames_gen);
        out.insert(out.end(), state_->out.begin(), state_->out.begin() + keep);
        out_ += keep;
    }
    // resample() pads what libsamplerate did not deliver with zeros, so durations agree.
    if (out_ < target) {
        out.insert(out.end(), std::size_t(target - out_), 0.0f);
        out_ = target;
    }
}

// ---- FeatureStream -----------------------------------------------------------------------------------

std::vector<double> frameEnergyDb(const Signal& mono, double fps, long frames) {
    std::vector<double> db(std::size_t(std::max(0L, frames)));
    const long n = long(mono.samples.size());
    const long half = std::max(1L, long(0.02 * mono.rate));
    for (long k = 0; k < frames; ++k)
        db[std::size_t(k)] = energyDb(mono.samples.data(), 0, n, long(std::llround(double(k) / fps * mono.rate)), half);
    return db;
}

FeatureStream::FeatureStream(Sets sets) : sets_(sets) {}

std::vector<FeatureFrame> FeatureStream::push(const float* samples, std::size_t count) {
    if (flushed_) throw std::logic_error("FeatureStream::push after flush");
    requireFinite(samples, count, total_);
    buf_.insert(buf_.end(), samples, samples + count);
    total_ += long(count);
    return emit(false);
}

std::vector<FeatureFrame> FeatureStream::flush() {
    if (flushed_) return {};
    flushed_ = true;
    return emit(true);
}

std::vector<FeatureFrame> FeatureStream::emit(bool atEnd) {
    const long frames = frameCount(std::size_t(total_));
    // Frames whose own window is complete get their features now, their energy (a wider
    // window) and mfcc39's deltas (the next frame) when those are in.
    long ready = frames;
    if (!atEnd) {
        const long byFraming = total_ >= kFramingLookahead ? (total_ - kFramingLookahead) / kFrameShift + 1 : 0;
        ready = std::min(byFraming, frames);
    }
    std::vector<FeatureFrame> done;
    if (ready > staticDone_) {
        const long first = staticDone_, count = ready - first;
        // The samples from 40(first - 2) on, zero outside the signal: frame first + j of the
        // offline signal is frame j + 2 of this piece, with the same zeros at the edges.
        const long begin = (first - 2) * kFrameShift;
        const long end = (ready - 1) * kFrameShift + kFrameLength / 2 + 2 * kFrameShift;
        Signal piece;
        piece.rate = kAnalysisRate;
        piece.samples.assign(std::size_t(end - begin), 0.0f);
        for (long i = std::max(begin, bufStart_); i < std::min(end, total_); ++i)
            piece.samples[std::size_t(i - begin)] = buf_[std::size_t(i - bufStart_)];
        Eigen::MatrixXf wave, stat, fb;
        const OneThread oneThread;
        if (sets_.waveform) wave = waveformFrames(piece);
        if (sets_.mfcc) stat = mfccStatic(piece);
        if (sets_.fbank) fb = fbank27(piece);
        for (long j = 0; j < count; ++j) {
            FeatureFrame f;
            f.index = first + j;
            if (sets_.waveform) f.waveform = wave.col(j + 2);
            if (sets_.mfcc) f.mfcc39 = stat.col(j + 2);  // statics now, deltas below
            if (sets_.fbank) f.fbank27 = fb.col(j + 2);
            pendingDelta_.push_back(std::move(f));
        }
        staticDone_ = ready;
    }
    // Deltas: frame t needs statics t-1 and t+1 (edge frames repeated, as deltas() does).
    const MfccConfig mc;
    const Eigen::Index nStatic = mc.order + 1;
    while (!pendingDelta_.empty()) {
        FeatureFrame& f = pendingDelta_.front();
        const long t = f.index;
        if (!atEnd && t * kFrameShift + kEnergyLookahead > total_) break;
        if (sets_.mfcc) {
            const bool last = atEnd && t == frames - 1;
            if (!last && t + 1 >= staticDone_) break;
            Eigen::MatrixXf three(nStatic, 3);
            three.col(0) = t == 0 ? f.mfcc39 : statics_.col(1);
            three.col(1) = f.mfcc39;
            three.col(2) = last ? f.mfcc39 : Eigen::VectorXf(pendingDelta_[1].mfcc39.head(nStatic));
            const Eigen::MatrixXf d = deltas(three, mc.deltaWindows);
            Eigen::VectorXf full(nStatic + d.rows());
            full << f.mfcc39, d.col(1);
            if (statics_.cols() != 2) statics_.resize(nStatic, 2);
            statics_.col(1) = f.mfcc39;
            f.mfcc39 = std::move(full);
        }
        f.energyDb = energyDb(buf_.data(), bufStart_, total_, t * kFrameShift, kEnergyLookahead);
        done.push_back(std::move(f));
        pendingDelta_.erase(pendingDelta_.begin());
        ++emitted_;
    }
    // Keep only the samples later frames can still reach: the next statics' piece and the
    // energy windows of the frames not yet emitted.
    const long keepFrom = std::max(0L, std::min((staticDone_ - 2) * kFrameShift, emitted_ * kFrameShift - kEnergyLookahead));
    if (keepFrom > bufStart_) {
        buf_.erase(buf_.begin(), buf_.begin() + (keepFrom - bufStart_));
        bufStart_ = keepFrom;
    }
    return done;
}

// ---- matrix products as in the offline batch ----------------------------------------------------
//
// A float matrix product does not sum every column alike: Eigen's kernel works on groups of 4
// columns, and a batch's last (width % 4) columns go through another kernel (a 1-column batch
// through a matrix-vector product), which changes their last bits. Offline, each net runs on a
// whole take cut into chunks whose widths are multiples of 16 but for the last, so only the
// take's last n % 4 columns are summed the other way, and the width of the product they are in
// depends on n. A stream computes every other column in full groups of 4 (padded with copies)
// and, at the end of the take, the last n % 4 as the offline product did. The chunk sizes are
// those of Mlp::predict (1024), MlpPass (>= 64, multiples of 16, about 4 per pass) and the
// callers (ContextRegressor::predict 2048, PostFilter::apply 4096); test_streaming checks them.
namespace {

long lastChunk(long n, long chunk) { return n - chunk * ((n - 1) / chunk); }

// Width of the product the last column of an offline batch of n columns is summed in.
long lastProductWidth(long n, long outerChunk) {
    if (outerChunk > 0) n = lastChunk(n, outerChunk);
    n = lastChunk(n, std::min(1024L, n));
    const long pass = (std::max(64L, (n + 3) / 4) + 15) / 16 * 16;
    return lastChunk(n, pass);
}

// run(x) column by column as the offline batch of `takeWidth` columns would give it, when x's
// columns are that batch's last (atEnd) or come before its last 3 (!atEnd).
template <class Run>
Eigen::MatrixXf runAsOffline(const Eigen::MatrixXf& x, bool atEnd, long takeWidth, long outerChunk, Run run) {
    const Eigen::Index w = x.cols();
    const Eigen::Index tail = atEnd ? Eigen::Index(takeWidth % 4) : 0;
    const bool ownProduct = tail > 0 && lastProductWidth(takeWidth, outerChunk) < 4;
    const Eigen::Index groups = w - tail;
    Eigen::MatrixXf out;
    Eigen::Index rows = -1;
    Eigen::MatrixXf y;
    if (groups > 0 || (tail > 0 && !ownProduct)) {
        const Eigen::Index padded = std::max<Eigen::Index>(4, (groups + 3) / 4 * 4);
        const Eigen::Index extra = ownProduct ? 0 : tail;
        Eigen::MatrixXf b(x.rows(), padded + extra);
        if (groups > 0) b.leftCols(groups) = x.leftCols(groups);
        for (Eigen::Index c = groups; c < padded; ++c) b.col(c) = x.col(std::max<Eigen::Index>(0, groups - 1));
        if (extra > 0) b.rightCols(extra) = x.rightCols(extra);
        y = run(b);
        rows = y.rows();
        out.resize(rows, w);
        if (groups > 0) out.leftCols(groups) = y.leftCols(groups);
        if (extra > 0) out.rightCols(extra) = y.rightCols(extra);
    }
    if (ownProduct) {
        const Eigen::MatrixXf t = run(Eigen::MatrixXf(x.rightCols(tail)));
        if (rows < 0) out.resize(t.rows(), w);
        out.rightCols(tail) = t;
    }
    return out;
}

}  // namespace

// ---- RegressionStream ------------------------------------------------------------------------------

namespace {
Eigen::MatrixXf denormalise(const Normaliser& n, const Eigen::MatrixXf& x) {
    return (x.array().colwise() / n.scale.array()).colwise() + n.mean.array();
}
int resolveLookahead(const ContextRegressor& r, int lookahead) {
    if (lookahead == kPaperLookahead) return r.context;
    if (lookahead < 0 || lookahead > r.context)
        throw std::invalid_argument("stream: lookahead " + std::to_string(lookahead) + " is outside 0.." +
                                    std::to_string(r.context) + " (the regression's context)");
    return lookahead;
}
}  // namespace

RegressionStream::RegressionStream(const ContextRegressor& regressor, const PostFilter* postfilter, int lookahead,
                                   int threads)
    : reg_(&regressor), pf_(postfilter), lookahead_(resolveLookahead(regressor, lookahead)), threads_(threads) {
    x_.resize(regressor.input.mean.size(), 0);
    raw_.resize(3, 0);
    if (pf_) {
        pfSum_.resize(3, 0);
        pfCount_.resize(0);
    }
}

int RegressionStream::dependsOnFrames() const { return lookahead_ + (pf_ ? pf_->window - 1 : 0); }

// With a hop > 1 the post-filter keeps `window` frames (the off-grid last window may cover them).
int RegressionStream::delayFrames() const {
    return std::max(lookahead_, kHeldFrames) + (pf_ ? (pf_->hop == 1 ? pf_->window - 1 : pf_->window) : 0);
}

Eigen::MatrixXf RegressionStream::push(const Eigen::MatrixXf& features) {
    if (flushed_) throw std::logic_error("RegressionStream::push after flush");
    if (features.rows() != x_.rows())
        throw std::invalid_argument("stream: " + std::to_string(features.rows()) + "-d features, the regression takes " +
                                    std::to_string(x_.rows()));
    if (features.cols() > 0) {
        const Eigen::MatrixXf norm = reg_->input.apply(features);
        Eigen::MatrixXf grown(x_.rows(), x_.cols() + norm.cols());
        grown << x_, norm;
        x_.swap(grown);
        in_ += features.cols();
    }
    const Eigen::MatrixXf motion = regress(in_ - std::max(lookahead_, kHeldFrames), false);
    return pf_ ? postfilter(motion, false) : (out_ += motion.cols(), motion);
}

Eigen::MatrixXf RegressionStream::flush() {
    if (flushed_) return Eigen::MatrixXf(3, 0);
    flushed_ = true;
    const Eigen::MatrixXf motion = regress(in_, true);
    return pf_ ? postfilter(motion, true) : (out_ += motion.cols(), motion);
}

// Regression output for frames regOut_ .. upTo-1: frame t's window is t-context .. t+context
// with frames outside 0 .. last replaced by the nearest (last = t + lookahead, or the final frame).
Eigen::MatrixXf RegressionStream::regress(long upTo, bool atEnd) {
    upTo = std::min(upTo, in_);
    if (upTo <= regOut_) return Eigen::MatrixXf(3, 0);
    const int context = reg_->context, span = 2 * context + 1;
    const Eigen::Index d = x_.rows();
    const long count = upTo - regOut_;
    Eigen::MatrixXf windows(d * span, count);
    for (long j = 0; j < count; ++j) {
        const long t = regOut_ + j;
        const long last = atEnd ? std::min(t + lookahead_, in_ - 1) : t + lookahead_;
        for (int o = 0; o < span; ++o) {
            const long f = std::clamp<long>(t + o - context, 0, last);
            windows.block(Eigen::Index(o) * d, j, d, 1) = x_.col(f - xStart_);
        }
    }
    const Eigen::MatrixXf out = denormalise(reg_->target, runAsOffline(windows, atEnd, in_, 2048, [&](const Eigen::MatrixXf& b) {
                                                  return reg_->net.predict(b, threads_);
                                              }));
    regOut_ = upTo;
    // Later frames reach back `context` frames.
    const long keepFrom = std::max(0L, regOut_ - context);
    if (keepFrom > xStart_) {
        const Eigen::MatrixXf rest = x_.rightCols(x_.cols() - (keepFrom - xStart_));
        x_ = rest;
        xStart_ = keepFrom;
    }
    return out;
}

// PostFilter::apply on the stream: the same windows (every hop, the last ending at the final
// frame), their outputs added per frame in the same order, a frame emitted once no later window
// can cover it.
Eigen::MatrixXf RegressionStream::postfilter(const Eigen::MatrixXf& motion, bool atEnd) {
    const int window = pf_->window, hop = pf_->hop;
    if (motion.cols() > 0) {
        const Eigen::MatrixXf norm = pf_->motion.apply(motion);
        Eigen::MatrixXf grown(3, raw_.cols() + norm.cols());
        grown << raw_, norm;
        raw_.swap(grown);
        Eigen::MatrixXf sums(3, pfSum_.cols() + norm.cols());
        sums << pfSum_, Eigen::MatrixXf::Zero(3, norm.cols());
        pfSum_.swap(sums);
        Eigen::VectorXf counts(pfCount_.size() + norm.cols());
        counts << pfCount_, Eigen::VectorXf::Zero(norm.cols());
        pfCount_.swap(counts);
    }
    const long avail = regOut_;  // normalised frames rawStart_ .. avail-1 are in raw_
    std::vector<long> starts;
    for (; nextWindow_ + window <= avail; nextWindow_ += hop) starts.push_back(nextWindow_);
    bool padded = false;
    if (atEnd) {
        if (avail < window) {
            if (avail > 0) padded = true;
        } else if (starts.empty() ? nextWindow_ - hop != avail - window : starts.back() != avail - window) {
            starts.push_back(avail - window);
        }
    }
    Eigen::MatrixXf in(3 * window, Eigen::Index(starts.size() + (padded ? 1 : 0)));
    for (std::size_t i = 0; i < starts.size(); ++i)
        in.col(Eigen::Index(i)) = Eigen::Map<const Eigen::VectorXf>(raw_.data() + 3 * (starts[i] - rawStart_), 3 * window);
    if (padded) {
        // A track shorter than the window: padded by repeating its last frame (PostFilter::apply).
        Eigen::MatrixXf p(3, window);
        p.leftCols(raw_.cols()) = raw_;
        for (Eigen::Index c = raw_.cols(); c < window; ++c) p.col(c) = raw_.col(raw_.cols() - 1);
        in.col(0) = Eigen::Map<const Eigen::VectorXf>(p.data(), 3 * window);
        starts.push_back(0);
        Eigen::MatrixXf sums = Eigen::MatrixXf::Zero(3, window);
        Eigen::VectorXf counts = Eigen::VectorXf::Zero(window);
        sums.leftCols(pfSum_.cols()) = pfSum_;
        pfSum_.swap(sums);
        pfCount_.swap(counts);
    }
    windowsDone_ += long(starts.size());
    if (in.cols() > 0) {
        const Eigen::MatrixXf out = runAsOffline(in, atEnd, windowsDone_, 4096, [&](const Eigen::MatrixXf& b) {
            return pf_->net.reconstruct(b, threads_);
        });
        for (std::size_t i = 0; i < starts.size(); ++i) {
            const long s = starts[i] - pfStart_;
            pfSum_.middleCols(s, window) += Eigen::Map<const Eigen::MatrixXf>(out.col(Eigen::Index(i)).data(), 3, window);
            pfCount_.segment(s, window).array() += 1.0f;
        }
    }
    // Frames no later window covers: before the next window, and (with hop > 1) clear of the
    // possible extra last window.
    long finalUpTo = atEnd ? avail : std::min(nextWindow_, hop == 1 ? nextWindow_ : avail - window);
    finalUpTo = std::max(finalUpTo, out_);
    const long m = finalUpTo - out_;
    if (m <= 0) return Eigen::MatrixXf(3, 0);
    const Eigen::MatrixXf filtered =
        pfSum_.leftCols(m).array().rowwise() / pfCount_.head(m).transpose().array();
    Eigen::MatrixXf result = denormalise(pf_->motion, filtered);
    out_ += m;
    // Drop what is emitted; windows still to come start at nextWindow_.
    const long dropSums = m;
    pfSum_ = Eigen::MatrixXf(pfSum_.rightCols(pfSum_.cols() - dropSums));
    pfCount_ = Eigen::VectorXf(pfCount_.tail(pfCount_.size() - dropSums));
    pfStart_ += dropSums;
    const long keepRaw = std::max(rawStart_, std::min(nextWindow_, avail));
    if (keepRaw > rawStart_ && !atEnd) {
        raw_ = Eigen::MatrixXf(raw_.rightCols(raw_.cols() - (keepRaw - rawStart_)));
        rawStart_ = keepRaw;
    }
    return result;
}

Eigen::MatrixXf predictWithLookahead(const ContextRegressor& regressor, const Eigen::MatrixXf& features, int lookahead,
                                     int threads) {
    RegressionStream s(regressor, nullptr, lookahead, threads);
    Eigen::MatrixXf a = s.push(features);
    Eigen::MatrixXf b = s.flush();
    Eigen::MatrixXf out(3, a.cols() + b.cols());
    out << a, b;
    return out;
}

// ---- MotionStream ------------------------------------------------------------------------------------

double StreamDelays::totalSeconds() const {
    return resamplerSeconds + double(featureSamples) / kAnalysisRate +
           double(lookaheadFrames + holdFrames + postfilterFrames) / kFrameRate;
}

struct MotionStream::Impl {
    struct System {
        const WaveformEmbedder* embedder = nullptr;  // null: mfcc39
        Eigen::MatrixXf wave;                        // waveform frames not yet embedded
        long frames = 0;                             // feature frames in
        std::unique_ptr<RegressionStream> regression;
        std::deque<Eigen::Vector3f> ready;
    };
    AnalysisResampler resampler;
    FeatureStream features;
    std::vector<System> systems;
    std::deque<double> energy;
    long nextFrame = 0;
    int threads = 1;
    std::vector<float> analysis;
    Impl(int rate, FeatureStream::Sets sets) : resampler(rate), features(sets) {}

    std::vector<StreamFrame> take(const std::vector<FeatureFrame>& frames, bool atEnd) {
        for (const FeatureFrame& f : frames) energy.push_back(f.energyDb);
        for (System& s : systems) {
            Eigen::MatrixXf input;
            const Eigen::Index d = s.embedder ? kFrameLength : (frames.empty() ? 0 : frames[0].mfcc39.size());
            Eigen::MatrixXf cols(d, Eigen::Index(frames.size()));
            for (std::size_t i = 0; i < frames.size(); ++i)
                cols.col(Eigen::Index(i)) = s.embedder ? frames[i].waveform : frames[i].mfcc39;
            s.frames += long(frames.size());
            if (s.embedder) {
                // The last kHeldFrames wait: one of them may be the take's last (see runAsOffline).
                Eigen::MatrixXf all(kFrameLength, s.wave.cols() + cols.cols());
                all << s.wave, cols;
                const Eigen::Index now = atEnd ? all.cols() : std::max<Eigen::Index>(0, all.cols() - kHeldFrames);
                if (now > 0)
                    input = runAsOffline(Eigen::MatrixXf(all.leftCols(now)), atEnd, s.frames, 0,
                                         [&](const Eigen::MatrixXf& b) { return s.embedder->embed(b, threads); });
                s.wave = all.rightCols(all.cols() - now);
            } else {
                input.swap(cols);
            }
            Eigen::MatrixXf motion;
            if (input.cols() > 0) motion = s.regression->push(input);
            if (atEnd) {
                Eigen::MatrixXf tail = s.regression->flush();
                Eigen::MatrixXf both(3, motion.cols() + tail.cols());
                if (motion.cols()) both.leftCols(motion.cols()) = motion;
                both.rightCols(tail.cols()) = tail;
                motion.swap(both);
            }
            for (Eigen::Index c = 0; c < motion.cols(); ++c) s.ready.push_back(motion.col(c));
        }
        std::vector<StreamFrame> out;
        for (;;) {
            bool all = !energy.empty();
            for (const System& s : systems) all = all && !s.ready.empty();
            if (!all) break;
            StreamFrame f;
            f.index = nextFrame++;
            f.energyDb = energy.front();
            energy.pop_front();
            for (System& s : systems) {
                f.rotation.push_back(s.ready.front());
                s.ready.pop_front();
            }
            out.push_back(std::move(f));
        }
        return out;
    }
};

MotionStream::MotionStream(const ModelSet& models, int inputRate, const StreamOptions& options) : options_(options) {
    requireRate(inputRate);
    FeatureStream::Sets sets;
    sets.waveform = false;
    sets.mfcc = false;
    std::vector<Impl::System> systems;
    for (const std::string& id : options.systems) {
        const SystemInfo* info = findSystem(id);
        if (!info) throw UsageError("stream: unknown system '" + id + "' (" + systemIdList() + ")");
        auto r = models.regressors.find(info->regressor);
        if (r == models.regressors.end())
            throw UsageError("no regression model for system '" + info->regressor + "' (" +
                             regressorFileName(info->regressor) + ") in the models folder");
        if (info->postfiltered && !models.hasPostfilter)
            throw UsageError("stream: " + id + " needs " + postfilterFileName() + ", not in the models folder");
        Impl::System s;
        if (info->regressor == "mfcc") {
            sets.mfcc = true;
        } else {
            auto e = models.embedders.find(info->regressor);
            if (e == models.embedders.end())
                throw UsageError("no " + info->regressor + " embedder (" + embedderFileName(info->regressor) +
                                 ") in the models folder");
            s.embedder = &e->second;
            sets.waveform = true;
        }
        s.regression = std::make_unique<RegressionStream>(r->second, info->postfiltered ? &models.postfilter : nullptr,
                                                          options.lookahead, options.threads);
        systems.push_back(std::move(s));
    }
    impl_ = std::make_unique<Impl>(inputRate, sets);
    impl_->systems = std::move(systems);
    impl_->threads = options.threads;
}

MotionStream::~MotionStream() = default;
MotionStream::MotionStream(MotionStream&&) noexcept = default;
MotionStream& MotionStream::operator=(MotionStream&&) noexcept = default;

std::vector<StreamFrame> MotionStream::push(const float* samples, std::size_t count) {
    impl_->analysis.clear();
    impl_->resampler.push(samples, count, impl_->analysis);
    return impl_->take(impl_->features.push(impl_->analysis.data(), impl_->analysis.size()), false);
}

std::vector<StreamFrame> MotionStream::flush() {
    impl_->analysis.clear();
    impl_->resampler.flush(impl_->analysis);
    std::vector<FeatureFrame> frames = impl_->features.push(impl_->analysis.data(), impl_->analysis.size());
    std::vector<FeatureFrame> tail = impl_->features.flush();
    frames.insert(frames.end(), std::make_move_iterator(tail.begin()), std::make_move_iterator(tail.end()));
    return impl_->take(frames, true);
}

// Frames past t a system's output t waits for in feature frames: the regression's wait, and
// an embedder's hold before it.
static int systemWaitFrames(const RegressionStream& r, bool embedder) {
    return r.delayFrames() + (embedder ? kHeldFrames : 0);
}

int MotionStream::featureWaitSamples() const {
    return impl_->features.sets().mfcc
               ? FeatureStream::kFramingLookahead + FeatureStream::kDeltaLookaheadFrames * kFrameShift
               : FeatureStream::kEnergyLookahead;
}

StreamDelays MotionStream::delays() const {
    StreamDelays d;
    d.resamplerSeconds = impl_->resampler.lookaheadSeconds();
    d.featureSamples = featureWaitSamples();
    d.lookaheadFrames = 0;
    int wait = 0;
    for (const auto& s : impl_->systems) {
        d.lookaheadFrames = std::max(d.lookaheadFrames, s.regression->lookahead());
        d.postfilterFrames = std::max(d.postfilterFrames, s.regression->dependsOnFrames() - s.regression->lookahead());
        wait = std::max(wait, systemWaitFrames(*s.regression, s.embedder != nullptr));
    }
    d.holdFrames = std::max(0, wait - d.lookaheadFrames - d.postfilterFrames);
    return d;
}

long MotionStream::inputCountFor(long analysisCount) const {
    // The last analysis sample needed is analysisCount - 1; the last input sample it reaches.
    const double seconds = double(analysisCount - 1) / kAnalysisRate + impl_->resampler.lookaheadSeconds();
    return long(std::floor(seconds * impl_->resampler.inputRate() + 1e-9)) + 1;
}

long MotionStream::frameDependsOnInputBefore(long t) const {
    long analysis = t * kFrameShift + FeatureStream::kEnergyLookahead;
    for (const auto& s : impl_->systems) {
        const long u = t + s.regression->dependsOnFrames() + (s.embedder ? 0 : FeatureStream::kDeltaLookaheadFrames);
        analysis = std::max(analysis, u * kFrameShift + FeatureStream::kFramingLookahead);
    }
    return inputCountFor(analysis);
}

long MotionStream::frameNeedsInputUntil(long t) const {
    long wait = 0;
    for (const auto& s : impl_->systems) wait = std::max<long>(wait, systemWaitFrames(*s.regression, s.embedder != nullptr));
    return inputCountFor((t + wait) * kFrameShift + featureWaitSamples());
}

long MotionStream::analysisSamples() const { return impl_->features.samples(); }

}  // namespace headmotion
