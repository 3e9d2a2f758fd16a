#include "headmotion/synth.h"

#include "headmotion/audio.h"
#include "headmotion/bvh.h"
#include "headmotion/error.h"
#include "headmotion/frame_rate.h"
#include "headmotion/motion.h"
#include "headmotion/seed.h"
#include "headmotion/table.h"

#include <fcntl.h>
#include <samplerate.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

extern char** environ;

namespace headmotion {

namespace {

// The corpus's streams under seed.h's rule: the take lengths, then one stream per take.
constexpr uint64_t kTakeLengthsTag = 0x1E6;
constexpr uint64_t kTakeTag = 0x7A6E;

int pick(Rng& rng, int n) { return int(rng.uniformBelow(uint64_t(n))); }

template <std::size_t N>
const char* pickWord(Rng& rng, const std::array<const char*, N>& words) {
    return words[std::size_t(pick(rng, int(N)))];
}

std::string makeSentence(Rng& rng) {
    static constexpr std::array<const char*, 16> determiners = {
        "The", "A", "My", "Our", "That", "This", "Every", "Her", "His", "Their", "One", "Some", "No", "Your", "Each", "Another"};
    static constexpr std::array<const char*, 24> adjectives = {
        "quiet", "bright", "old", "little", "careful", "strange", "heavy", "gentle", "tired", "clever", "yellow",
        "distant", "patient", "noisy", "curious", "silver", "broken", "famous", "simple", "narrow", "happy",
        "sudden", "ancient", "wooden"};
    static constexpr std::array<const char*, 28> nouns = {
        "teacher", "river", "engine", "garden", "window", "doctor", "letter", "mountain", "student", "kitchen",
        "painter", "village", "question", "machine", "forest", "singer", "market", "bridge", "morning", "story",
        "captain", "library", "island", "neighbour", "picture", "station", "farmer", "problem"};
    static constexpr std::array<const char*, 24> verbs = {
        "found", "crossed", "remembered", "followed", "carried", "opened", "noticed", "painted", "visited",
        "described", "repaired", "watched", "explained", "answered", "cleaned", "measured", "borrowed", "built",
        "ignored", "discovered", "finished", "changed", "defended", "reached"};
    static constexpr std::array<const char*, 16> endings = {
        "before the rain started", "after a long day", "without saying a word", "on the other side of town",
        "late in the evening", "for the very first time", "just as we expected", "in the middle of winter",
        "with great care", "near the old station", "while everyone was watching", "at the end of the summer",
        "as quickly as possible", "in a hurry", "without any help", "once again"};
    static constexpr std::array<const char*, 8> openers = {
        "Well,", "Honestly,", "You know,", "Actually,", "So,", "Yesterday,", "Of course,", "I think"};
    std::string s;
    const int form = pick(rng, 5);
    if (form == 0) s += std::string(pickWord(rng, openers)) + " ";
    std::string det = pickWord(rng, determiners);
    if (form == 0) det[0] = char(std::tolower(static_cast<unsigned char>(det[0])));
    if (form == 1) {
        s += "Did ";
        det[0] = char(std::tolower(static_cast<unsigned char>(det[0])));
    }
    s += det + " " + pickWord(rng, adjectives) + " " + pickWord(rng, nouns) + " ";
    if (form == 1) return s + "really notice the " + pickWord(rng, nouns) + "?";
    s += std::string(pickWord(rng, verbs)) + " the " + pickWord(rng, adjectives) + " " + pickWord(rng, nouns);
    if (form >= 2) s += std::string(", ") + pickWord(rng, endings);
    if (form == 4) s += std::string(", and then ") + pickWord(rng, verbs) + " the " + pickWord(rng, nouns);
    s += pick(rng, 6) == 0 ? "!" : ".";
    return s;
}

// Runs a program with argv, stdin/stdout/stderr on /dev/null; exit status, or -1.
int runQuiet(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Drops leading and trailing near-silence so a segment starts and ends with speech.
std::vector<float> trimSilence(const std::vector<float>& x) {
    constexpr float threshold = 1e-3f;
    std::size_t b = 0, e = x.size();
    while (b < e && std::abs(x[b]) <= threshold) ++b;
    while (e > b && std::abs(x[e - 1]) <= threshold) --e;
    return std::vector<float>(x.begin() + std::ptrdiff_t(b), x.begin() + std::ptrdiff_t(e));
}

std::vector<float> espeakUtterance(const SynthOptions& options, const std::string& tmpWav, const std::string& voice,
                                   int speed, int pitch, const std::string& sentence) {
    const int rc = runQuiet({options.espeakProgram, "-w", tmpWav, "-v", voice, "-s", std::to_string(speed), "-p",
                             std::to_string(pitch), sentence});
    if (rc != 0)
        throw std::runtime_error(options.espeakProgram + " failed (exit " + std::to_string(rc) + ") on: " + sentence);
    const Signal s = mixToMono(readAudio(tmpWav));
    if (s.rate == options.sampleRate) return trimSilence(s.samples);
    // Medium-quality sinc (97 dB, 90 % band) is plenty for a synthetic voice and five times
    // faster than the best converter that audio.h uses: it keeps 30 minutes under a minute.
    std::vector<float> out(std::size_t(double(s.samples.size()) * options.sampleRate / s.rate) + 64);
    SRC_DATA d{};
    d.data_in = s.samples.data();
    d.input_frames = long(s.samples.size());
    d.data_out = out.data();
    d.output_frames = long(out.size());
    d.src_ratio = double(options.sampleRate) / s.rate;
    const int err = src_simple(&d, SRC_SINC_MEDIUM_QUALITY, 1);
    if (err != 0) throw std::runtime_error(std::string("synth: resampling failed: ") + src_strerror(err));
    out.resize(std::size_t(d.output_frames_gen));
    return trimSilence(out);
}

// Stand-in voice: voiced syllables with a declining F0 and two-formant harmonic spectra.
std::vector<float> builtinUtterance(Rng& rng, int rate, int speed, int pitch, const std::string& sentence) {
    static constexpr std::array<std::array<double, 2>, 6> vowels = {
        {{730, 1090}, {270, 2290}, {300, 870}, {530, 1840}, {570, 840}, {640, 1190}}};
    int words = 1;
    for (char c : sentence) words += c == ' ';
    const int syllables = std::max(2, int(words * 1.5));
    const double tempo = 160.0 / std::max(speed, 60);
    const double f0Base = 90.0 + 1.5 * pitch;
    std::vector<float> out;
    double phase = 0;
    for (int k = 0; k < syllables; ++k) {
        const double dur = rng.uniform(0.12, 0.25) * tempo;
        const auto& v = vowels[std::size_t(pick(rng, int(vowels.size())))];
        const double f0 = f0Base * (1.15 - 0.3 * double(k) / syllables) * rng.uniform(0.95, 1.05);
        const int harmonics = std::max(1, std::min(40, int(0.45 * rate / f0)));
        std::vector<double> amp(static_cast<std::size_t>(harmonics));
        for (int h = 1; h <= harmonics; ++h) {
            const double f = h * f0;
            amp[std::size_t(h - 1)] = (std::exp(-std::pow((f - v[0]) / 120.0, 2)) +
                                       0.6 * std::exp(-std::pow((f - v[1]) / 180.0, 2)) + 0.05) / std::sqrt(double(h));
        }
        const std::size_t n = std::size_t(dur * rate);
        for (std::size_t i = 0; i < n; ++i) {
            const double u = double(i) / double(n);
            const double env = std::sqrt(std::sin(M_PI * u));
            phase += 2.0 * M_PI * f0 / rate;
            if (phase > 2.0 * M_PI) phase -= 2.0 * M_PI;
            double y = 0;
            for (int h = 0; h < harmonics; ++h) y += amp[std::size_t(h)] * std::sin((h + 1) * phase);
            out.push_back(float(0.15 * env * y));
        }
        if (pick(rng, 3) == 0) out.insert(out.end(), std::size_t(0.04 * rate), 0.0f);  // word break
    }
    return trimSilence(out);
}

bool espeakWorks(const SynthOptions& options) { return runQuiet({options.espeakProgram, "--version"}) == 0; }

std::string takeName(std::size_t i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "take_%03zu", i);
    return buf;
}

struct TempFolder {
    std::string path;
    ~TempFolder() {
        std::error_code ec;
        if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
};

}  // namespace

Eigen::Index synthFrameCount(std::size_t samples, int rate) {
    if (rate <= 0) return 0;
    return Eigen::Index(double(samples) * kFrameRate / rate + 1e-9);
}

Eigen::VectorXd synthLogEnergy(const std::vector<float>& samples, int rate) {
    const Eigen::Index frames = synthFrameCount(samples.size(), rate);
    const std::size_t hop = std::size_t(std::lround(double(rate) / kFrameRate));
    const std::size_t window = std::size_t(std::lround(rate * 0.025));
    std::vector<double> prefix(samples.size() + 1, 0.0);
    for (std::size_t i = 0; i < samples.size(); ++i) prefix[i + 1] = prefix[i] + double(samples[i]) * samples[i];
    Eigen::VectorXd e(frames);
    for (Eigen::Index k = 0; k < frames; ++k) {
        const std::size_t b = std::size_t(k) * hop;
        const std::size_t end = std::min(samples.size(), b + window);
        const double mean = end > b ? (prefix[end] - prefix[b]) / double(end - b) : 0.0;
        e[k] = std::log(1e-6 + mean);
    }
    return e;
}

namespace {

Eigen::Index lagFrames(double ms) { return Eigen::Index(std::lround(ms / 1000.0 * kFrameRate)); }

// First-order low-pass with time constant `seconds`, started at the first value.
Eigen::VectorXd lowPass(const Eigen::VectorXd& e, double seconds) {
    Eigen::VectorXd s(e.size());
    const double a = 1.0 - std::exp(-1.0 / (kFrameRate * seconds));
    for (Eigen::Index k = 0; k < e.size(); ++k) s[k] = k == 0 ? e[0] : s[k - 1] + a * (e[k] - s[k - 1]);
    return s;
}

// x delayed by `lag` frames (the first value repeated), minus its mean.
Eigen::VectorXd delayedCentred(const Eigen::VectorXd& x, Eigen::Index lag) {
    Eigen::VectorXd d(x.size());
    for (Eigen::Index k = 0; k < x.size(); ++k) d[k] = x[std::max<Eigen::Index>(0, k - lag)];
    if (d.size() > 0) d.array() -= d.mean();
    return d;
}

constexpr double kOnsetGain = 0.02;       // rad per neper of rise
constexpr int kOnsetFrames = 10;          // the rise over 100 ms
constexpr double kYawGain = -0.01;        // rad per neper, turning away as the voice swells
constexpr double kYawSmoothingSeconds = 0.3;
constexpr int kYawExtraLagFrames = 10;    // the yaw follows 100 ms after the nod

}  // namespace

const std::vector<std::string>& synthRules() {
    static const std::vector<std::string> rules{"energy", "onset", "two-axis"};
    return rules;
}

Eigen::VectorXd synthPitch(const std::vector<float>& samples, int rate, double lagMs) {
    return kSynthPitchGain * delayedCentred(lowPass(synthLogEnergy(samples, rate), kSynthSmoothingSeconds), lagFrames(lagMs));
}

SynthCoupling synthCoupling(const std::vector<float>& samples, int rate, const SynthOptions& options) {
    const Eigen::VectorXd e = synthLogEnergy(samples, rate);
    const Eigen::Index lag = lagFrames(options.lagMs);
    SynthCoupling c;
    c.yaw = Eigen::VectorXd::Zero(e.size());
    if (options.rule == "energy" || options.rule == "two-axis") {
        c.pitch = synthPitch(samples, rate, options.lagMs);
        if (options.rule == "two-axis")
            c.yaw = kYawGain * delayedCentred(lowPass(e, kYawSmoothingSeconds), lag + kYawExtraLagFrames);
    } else if (options.rule == "onset") {
        const Eigen::VectorXd s = lowPass(e, kSynthSmoothingSeconds);
        Eigen::VectorXd rise(s.size());
        for (Eigen::Index k = 0; k < s.size(); ++k) rise[k] = std::max(0.0, s[k] - s[std::max<Eigen::Index>(0, k - kOnsetFrames)]);
        c.pitch = kOnsetGain * delayedCentred(rise, lag);
    } else {
        throw std::invalid_argument("synth: unknown rule '" + options.rule + "' (energy, onset or two-axis)");
    }
    return c;
}

std::string synthRuleText(const SynthOptions& options) {
    const long lag = long(lagFrames(options.lagMs));
    const std::string lagLine = lag == 0 ? "  d[k]     = s[k]                                                       (no lag)\n"
                                         : "  d[k]     = s[max(0, k - " + std::to_string(lag) + ")]                                 (lag " +
                                               std::to_string(lag * 10) + " ms: the motion follows the speech)\n";
    const bool onset = options.rule == "onset", twoAxis = options.rule == "two-axis";
    const std::string pitchLine =
        onset ? "  u[k]     = max(0, s[k] - s[max(0, k - 10)])                          (the 100 ms rise: onsets)\n"
                "  pitch[k] = 0.02 * (u[max(0, k - " + std::to_string(lag) + ")] - its mean over the take)         (about x: nod; rule onset)\n"
              : "  pitch[k] = 0.01 * (d[k] - mean_k d[k])                                (about x: nod)\n";
    const std::string yawTerm = twoAxis ? " + v[k]" : "";
    const std::string yawLines =
        twoAxis ? "  q[k]     = q[k-1] + b*(e[k] - q[k-1]), q[0] = e[0], b = 1 - exp(-1/(100*0.3))  (tau 300 ms)\n"
                  "  v[k]     = -0.01 * (q[max(0, k - " + std::to_string(lag + kYawExtraLagFrames) + ")] - its mean over the take)   (rule two-axis: the yaw "
                  "follows " + std::to_string(10 * (lag + kYawExtraLagFrames)) + " ms later)\n"
                : "";
    return "headmotion synthetic corpus: head motion made from the speech by a known rule" +
           std::string(onset || twoAxis ? " (" + options.rule + ")" : "") + ".\n"
           "Motion at 100 frames/s; frame k covers samples [k*160, k*160+400) of the 16 kHz WAV as\n"
           "written (16-bit), shortened at the end of the take. Rotation vectors in radians.\n"
           "  e[k]     = ln(1e-6 + mean(x^2) over frame k)\n"
           "  s[k]     = s[k-1] + a*(e[k] - s[k-1]), s[0] = e[0], a = 1 - exp(-1/(100*0.1))  (low-pass, tau 100 ms)\n"
           + lagLine + pitchLine +
           "  yaw[k]   = sum_{i=1..3} A_i*sin(2*pi*f_i*k/100 + phi_i)" + yawTerm + ",\n"
           "             A_i ~ U(0.02,0.05), f_i ~ U(0.05,0.4) Hz, phi_i ~ U(0,2*pi), per take   (about y)\n" + yawLines +
           "  roll[k]  = 0.01 * n[k], n[k] = rho*n[k-1] + sqrt(1-rho^2)*w[k], n[0] = w[0],\n"
           "             w ~ N(0,1), rho = exp(-1/5)                                (about z)\n"
           "  head orientation R[k] = exp([pitch, yaw, roll]) (rotation vector)\n"
           "Files per take: take_NNN.wav (16 kHz mono), take_NNN.bvh (Hips->Spine->Neck->Head, Head joint\n"
           "carries R[k], ZYX degrees, 100 fps), take_NNN_segments.csv (start,end of each utterance, s),\n"
           "take_NNN_rule.csv (time,pitch,yaw,roll exactly as above).\n"
           + (twoAxis ? "Pitch and the yaw's second term depend on the speech; the sway and roll are unpredictable\n"
                        "from the audio by construction.\n"
                      : "Only pitch depends on the speech: a model that predicts pitch from audio is right; yaw and\n"
                        "roll are unpredictable from the audio by construction.\n");
}

SynthReport synthCorpus(double minutes, uint64_t seed, const std::string& outDir) {
    return synthCorpus(minutes, seed, outDir, SynthOptions{});
}

namespace {

void checkSynthOptions(double minutes, const SynthOptions& options) {
    if (!(minutes >= 0.05) || !(minutes <= 60.0 * 24.0))
        throw UsageError("synth: minutes must be between 0.05 and 1440, got " + std::to_string(minutes));
    if (!(options.minTakeSeconds > 0) || options.maxTakeSeconds < options.minTakeSeconds || options.sampleRate < 8000)
        throw UsageError("synth: bad take length or sample rate options");
    if (std::find(synthRules().begin(), synthRules().end(), options.rule) == synthRules().end())
        throw UsageError("synth: unknown rule '" + options.rule + "' (energy, onset or two-axis)");
}

// Whether the takes are spoken by espeak-ng (true) or the built-in voice.
bool useEspeakFor(const SynthOptions& options) {
    if (options.voice == "builtin") return false;
    if (options.voice == "espeak") {
        if (!espeakWorks(options))
            throw std::runtime_error(options.espeakProgram + " not found or not working (Debian package espeak-ng)");
        return true;
    }
    if (options.voice == "auto") return espeakWorks(options);
    throw UsageError("synth: voice must be auto, espeak or builtin, got '" + options.voice + "'");
}

// Take lengths: U(min, max), the last one absorbing a remainder shorter than a take.
std::vector<double> takeLengths(double minutes, uint64_t seed, const SynthOptions& options) {
    Rng master(seed, kTakeLengthsTag);
    std::vector<double> lengths;
    double remaining = minutes * 60.0;
    while (remaining > 1e-9) {
        double len = master.uniform(options.minTakeSeconds, options.maxTakeSeconds);
        if (len > remaining || remaining - len < options.minTakeSeconds) len = remaining;
        lengths.push_back(len);
        remaining -= len;
    }
    return lengths;
}

// The voice that speaks every take: espeak-ng (through a scratch WAV) or the built-in one.
struct Speaker {
    const SynthOptions& options;
    bool espeak;
    std::string tmpWav;

    std::string pickVoice(Rng& rng) const {
        static constexpr std::array<const char*, 6> voices = {"en-us",          "en-gb",  "en-gb-x-rp",
                                                              "en-gb-scotland", "en-029", "en-gb-x-gbclan"};
        static constexpr std::array<const char*, 9> variants = {"", "+f1", "+f2", "+f3", "+f4", "+m1", "+m2", "+m3", "+m4"};
        return espeak ? std::string(voices[std::size_t(pick(rng, int(voices.size())))]) +
                            variants[std::size_t(pick(rng, int(variants.size())))]
                      : "builtin";
    }
};

// The yaw's slow sway: three sines per take.
struct Sway {
    std::array<double, 3> amp, freq, phase;
};

Sway drawSway(Rng& rng) {
    Sway s;
    for (std::size_t i = 0; i < 3; ++i) {
        s.amp[i] = rng.uniform(0.02, 0.05);
        s.freq[i] = rng.uniform(0.05, 0.4);
        s.phase[i] = rng.uniform(0.0, 2.0 * M_PI);
    }
    return s;
}

// A take's speech: utterances and pauses after a short lead-in, `target` samples in all, the
// last 0.3 s or more silent; each utterance's [start, end) in seconds.
struct TakeSpeech {
    std::vector<float> audio;
    std::vector<std::pair<double, double>> segments;
    double speechSeconds = 0;
};

TakeSpeech speakTake(Rng& rng, const Speaker& speaker, const std::string& voice, std::size_t target) {
    const int rate = speaker.options.sampleRate;
    TakeSpeech out;
    std::vector<float>& audio = out.audio;
    audio.assign(std::size_t(rng.uniform(0.3, 1.0) * rate), 0.0f);
    int silentUtterances = 0;
    while (true) {
        const std::string sentence = makeSentence(rng);
        const int speed = 130 + pick(rng, 61);
        const int pitch = 30 + pick(rng, 41);
        const double pause = rng.uniform(0.3, 2.0);
        std::vector<float> u = speaker.espeak ? espeakUtterance(speaker.options, speaker.tmpWav, voice, speed, pitch, sentence)
                                              : builtinUtterance(rng, rate, speed, pitch, sentence);
        if (u.empty()) {
            if (++silentUtterances > 20) throw std::runtime_error("synth: the voice produces no sound");
            continue;
        }
        // Keep at least 0.3 s of silence at the end of the take.
        if (audio.size() + u.size() + std::size_t(0.3 * rate) > target) break;
        out.segments.emplace_back(double(audio.size()) / rate, double(audio.size() + u.size()) / rate);
        out.speechSeconds += double(u.size()) / rate;
        audio.insert(audio.end(), u.begin(), u.end());
        audio.insert(audio.end(), std::size_t(pause * rate), 0.0f);
        if (audio.size() >= target) break;
    }
    audio.resize(target, 0.0f);
    for (float& x : audio) x = std::clamp(x, -1.0f, 1.0f);
    return out;
}

// The head's rotation per frame: the coupled pitch (and yaw term), the sway, and AR(1) roll.
MotionTrack headTrack(Rng& rng, const SynthCoupling& coupled, const Sway& sway, const std::string& source) {
    const Eigen::VectorXd& pitch = coupled.pitch;
    const Eigen::Index frames = pitch.size();
    MotionTrack head = gridTrack(Eigen::Matrix3Xd(3, frames), kFrameRate, 0.0, source);
    const double rho = std::exp(-1.0 / 5.0);
    double noise = 0;
    for (Eigen::Index k = 0; k < frames; ++k) {
        const double w = rng.normal();
        noise = k == 0 ? w : rho * noise + std::sqrt(1.0 - rho * rho) * w;
        double yaw = coupled.yaw[k];
        for (std::size_t i = 0; i < 3; ++i)
            yaw += sway.amp[i] * std::sin(2.0 * M_PI * sway.freq[i] * double(k) / kFrameRate + sway.phase[i]);
        head.rotvec.col(k) << pitch[k], yaw, kSynthRollScale * noise;
    }
    return head;
}

void writeRuleTable(const std::string& path, const MotionTrack& head) {
    Table rule;
    rule.columns = {"time", "pitch", "yaw", "roll"};
    rule.rows.resize(head.frames(), 4);
    for (Eigen::Index k = 0; k < head.frames(); ++k) {
        rule.rows(k, 0) = double(k) / kFrameRate;
        rule.rows.block<1, 3>(k, 1) = head.rotvec.col(k).transpose();
    }
    writeTable(path, rule);
}

void writeSegments(const std::string& path, const std::vector<std::pair<double, double>>& segments) {
    Table seg;
    seg.columns = {"start", "end"};
    seg.rows.resize(Eigen::Index(segments.size()), 2);
    for (std::size_t i = 0; i < segments.size(); ++i) {
        seg.rows(Eigen::Index(i), 0) = segments[i].first;
        seg.rows(Eigen::Index(i), 1) = segments[i].second;
    }
    writeTable(path, seg);
}

// Take t of the corpus, `seconds` long: its WAV, BVH, segments and rule files.
SynthTake synthTake(std::size_t t, double seconds, uint64_t seed, const std::string& outDir, const Speaker& speaker) {
    const SynthOptions& options = speaker.options;
    const int rate = options.sampleRate;
    Rng rng(seedFor(seed, kTakeTag), t);
    SynthTake take;
    const std::string stem = outDir + "/" + takeName(t);
    take.wav = stem + ".wav";
    take.bvh = stem + ".bvh";
    take.segments = stem + "_segments.csv";
    take.rule = stem + "_rule.csv";
    take.voice = speaker.pickVoice(rng);
    // Motion parameters first, so they do not depend on how long the speech came out.
    const Sway sway = drawSway(rng);

    const std::size_t target = std::size_t(std::llround(seconds * rate));
    TakeSpeech speech = speakTake(rng, speaker, take.voice, target);
    take.speechSeconds = speech.speechSeconds;
    take.utterances = int(speech.segments.size());
    take.seconds = double(target) / rate;

    Signal signal;
    signal.rate = rate;
    signal.channels = 1;
    signal.samples = std::move(speech.audio);
    writeWav(take.wav, signal);
    // The rule runs on the audio as stored (16-bit), so it can be recomputed from the WAV.
    const Signal stored = mixToMono(readAudio(take.wav));
    const MotionTrack head = headTrack(rng, synthCoupling(stored.samples, stored.rate, options), sway, take.bvh);
    writeBvh(take.bvh, headSkeletonBvh(head));
    writeRuleTable(take.rule, head);
    writeSegments(take.segments, speech.segments);
    return take;
}

}  // namespace

SynthReport synthCorpus(double minutes, uint64_t seed, const std::string& outDir, const SynthOptions& options) {
    checkSynthOptions(minutes, options);
    ensureDirectory(outDir);

    SynthReport report;
    report.outDir = outDir;
    report.seed = seed;
    const bool useEspeak = useEspeakFor(options);
    report.engine = useEspeak ? "espeak-ng" : "builtin";

    TempFolder tmp;
    tmp.path = outDir + "/.synth-tmp-" + std::to_string(::getpid());
    std::filesystem::create_directories(tmp.path);
    const Speaker speaker{options, useEspeak, tmp.path + "/utterance.wav"};

    const std::vector<double> lengths = takeLengths(minutes, seed, options);
    for (std::size_t t = 0; t < lengths.size(); ++t) {
        SynthTake take = synthTake(t, lengths[t], seed, outDir, speaker);
        report.totalSeconds += take.seconds;
        report.speechSeconds += take.speechSeconds;
        report.utterances += take.utterances;
        report.takes.push_back(std::move(take));
    }

    report.ruleFile = outDir + "/rule.txt";
    const std::string text = synthRuleText(options);
    writeFileAtomically(report.ruleFile, [&](std::ostream& os) { os << text; });
    return report;
}

}  // namespace headmotion
