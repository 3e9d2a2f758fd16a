// A synthetic corpus whose head motion is tied to the speech by a known rule, so the whole
// pipeline (features -> CCCAE -> regression -> metrics) can be checked end to end without
// real motion capture.
//
//   SynthReport r = synthCorpus(30, 1, "corpus/");   // 30 minutes, seed 1
//   // corpus/take_000.wav, take_000.bvh, take_000_segments.csv, take_000_rule.csv, rule.txt
//
// THE RULE (also written to rule.txt in the folder). Motion runs at 100 frames/s; frame k
// covers samples [k*160, k*160 + 400) of the 16 kHz audio as written to the WAV (read back,
// so 16-bit quantisation is included), shortened at the end of the take.
//   e[k]     = ln(1e-6 + mean of x^2 over frame k)                  log-energy, nepers
//   s[k]     = s[k-1] + a * (e[k] - s[k-1]), s[0] = e[0],
//              a = 1 - exp(-1 / (100 * 0.1))                         1st-order low-pass, tau 100 ms
//   d[k]     = s[max(0, k - lag)], lag = SynthOptions::lagMs / 10 frames (default 0, below);
//              the motion follows the speech by the lag
//   pitch[k] = 0.01 rad * (d[k] - mean over the take of d)           (nod; rotation about x)
//   yaw[k]   = sum_{i=1..3} A_i sin(2 pi f_i k / 100 + phi_i),        (about y)
//              A_i ~ U(0.02, 0.05) rad, f_i ~ U(0.05, 0.4) Hz, phi_i ~ U(0, 2 pi), per take
//   roll[k]  = 0.01 rad * n[k], n[k] = rho n[k-1] + sqrt(1 - rho^2) w[k], n[0] = w[0],
//              w ~ N(0, 1), rho = exp(-1/5) (tau 50 ms)                (about z)
//   head orientation R[k] = exp([pitch, yaw, roll]) (rotation vector, radians)
// The BVH (headSkeletonBvh: Hips -> Spine -> Neck -> Head, 100 fps, ZYX degrees) carries R[k]
// on the Head joint; take_NNN_rule.csv holds time,pitch,yaw,roll exactly; so
// headMotion(readBvh(bvh)) == relativeRotvecs(R, meanOrientation(R)) up to BVH rounding.
//
// Speech: espeak-ng, one call per utterance (`espeak-ng -w u.wav -v <voice> -s <speed> -p
// <pitch> "<sentence>"`), seeded sentences from word lists; one voice per take, speed 130-190
// words/min and pitch 30-70 per utterance; leading/trailing silence of each utterance trimmed,
// resampled to 16 kHz (libsamplerate medium sinc), separated by 0.3-2 s of digital silence (a take starts with 0.3-1 s of
// silence and ends with silence). take_NNN_segments.csv lists start,end (seconds) of each
// utterance. Without espeak-ng (or with SynthOptions::voice = "builtin") a small additive
// vowel synthesiser stands in, so the corpus can always be made.
// Everything is drawn from seed.h's generator, one stream per take: the same seed and options give
// byte-identical files.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace headmotion {

struct SynthOptions {
    double minTakeSeconds = 60;   // takes are U(min, max) long; the last absorbs a remainder < min
    double maxTakeSeconds = 120;
    int sampleRate = 16000;
    std::string voice = "auto";   // "auto" (espeak-ng if found, else builtin), "espeak", "builtin"
    std::string espeakProgram = "espeak-ng";
    // How long the planted motion follows the speech (ms, 0..2000, rounded to 10 ms frames).
    // Default no delay: the CCCAE's CCA term relates each speech frame to the motion of the same
    // frame, so the paper's method needs the coupling visible frame by frame. Measured on a
    // 20-minute corpus, the frame log energy correlates 0.54 with the undelayed smoothed energy
    // over speaking frames but 0.04 at a 50 ms and -0.05..-0.10 at a 200 ms delay. A lag is for
    // testing lag-aware analysis and models (`headmotion lag`).
    double lagMs = 0.0;
    // Which rule couples the motion to the speech (rule.txt states it in full; synthCoupling):
    //   "energy"   the nod follows the smoothed log energy (above; the default);
    //   "onset"    nods on rises of loudness: the 100 ms rise of the smoothed energy, clipped at 0;
    //   "two-axis" the nod as "energy", and the yaw also turns against a slower (300 ms) energy
    //              envelope, later than the nod by lagMs + 100 ms: two axes at two lags.
    std::string rule = "energy";
};

struct SynthTake {
    std::string wav, bvh, segments, rule;  // paths
    double seconds = 0;                    // take duration
    double speechSeconds = 0;              // sum of utterance lengths
    int utterances = 0;
    std::string voice;                     // espeak voice or "builtin"
};

struct SynthReport {
    std::string outDir;
    std::string ruleFile;          // outDir/rule.txt
    std::string engine;            // "espeak-ng" or "builtin"
    uint64_t seed = 0;
    std::vector<SynthTake> takes;
    double totalSeconds = 0;
    double speechSeconds = 0;
    int utterances = 0;
};

// Makes `minutes` of corpus in outDir (created if missing; existing take files are replaced
// atomically). std::runtime_error if espeak is asked for and cannot run; InputError if
// outDir is not a folder.
SynthReport synthCorpus(double minutes, uint64_t seed, const std::string& outDir);
SynthReport synthCorpus(double minutes, uint64_t seed, const std::string& outDir, const SynthOptions& options);

// The rule's constants.
constexpr double kSynthPitchGain = 0.01;        // rad per neper
constexpr double kSynthSmoothingSeconds = 0.1;  // low-pass time constant
constexpr double kSynthRollScale = 0.01;        // rad

// Motion frames for a take of `samples` samples at `rate` Hz: floor(samples * 100 / rate).
Eigen::Index synthFrameCount(std::size_t samples, int rate);
// e[k] of the rule (nepers), one per motion frame.
Eigen::VectorXd synthLogEnergy(const std::vector<float>& samples, int rate);
// pitch[k] of the "energy" rule (radians) from the mono samples of a take, following the speech by lagMs.
Eigen::VectorXd synthPitch(const std::vector<float>& samples, int rate, double lagMs = 0.0);
// The speech-driven part of the motion under options.rule: the pitch, and what is added to the
// yaw's sway (zero except for "two-axis"). std::invalid_argument for an unknown rule.
struct SynthCoupling {
    Eigen::VectorXd pitch, yaw;
};
SynthCoupling synthCoupling(const std::vector<float>& samples, int rate, const SynthOptions& options);
const std::vector<std::string>& synthRules();  // "energy", "onset", "two-axis"

// The rule text written to rule.txt, with the rule and the lag.
std::string synthRuleText(const SynthOptions& options = {});

}  // namespace headmotion
