// The streaming path (streaming.h) on an experiment's models; used by bench/stream_bench.sh.
//
//   stream_bench speed <experiment DIR> <audio> <rate> <systems,...>
//       streams the audio (resampled to <rate> first, as a device would deliver it) in 10 ms
//       blocks and prints the time per block: mean, median, 99th percentile, max, in ms, and
//       the frames per second that makes on one thread.
//   stream_bench lookahead <experiment DIR> <out dir> <L,...>
//       the experiment's test split predicted piece by piece as the experiment does, with the
//       regression's look-ahead cut to each L (predictWithLookahead; L = the context is the
//       paper's model), every regression with and without the post-filter: one motion CSV per
//       system and L, <out>/<system>_L<L>.csv, for `headmotion evaluate --system`.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "headmotion/audio.h"
#include "headmotion/experiment_dir.h"
#include "headmotion/features.h"
#include "headmotion/models.h"
#include "headmotion/motion_csv.h"
#include "headmotion/streaming.h"
#include "headmotion/systems.h"

using namespace headmotion;

namespace {

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

int speed(const std::string& dir, const std::string& audio, int rate, const std::vector<std::string>& systems) {
    const ModelSet models = loadModels(openExperimentFolder(dir).paths.models());
    const Signal device = resample(mixToMono(readAudio(audio)), rate);
    StreamOptions o;
    o.systems = systems;
    MotionStream s(models, rate, o);
    const std::size_t block = std::size_t(rate / 100);
    std::vector<double> ms;
    long frames = 0;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t at = 0; at + block <= device.samples.size(); at += block) {
        const auto t0 = std::chrono::steady_clock::now();
        frames += long(s.push(device.samples.data() + at, block).size());
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double v : ms) mean += v / double(ms.size());
    std::string names;
    for (const auto& id : systems) names += (names.empty() ? "" : ",") + id;
    std::printf("%s at %d Hz, %zu blocks of 10 ms (%.1f s of audio): per block mean %.3f ms, median %.3f, p99 %.3f, max %.3f; "
                "%.0f frames/s on one thread (real time needs 100)\n",
                names.c_str(), rate, ms.size(), double(ms.size()) / 100.0, mean, sorted[sorted.size() / 2],
                sorted[std::size_t(0.99 * double(sorted.size()))], sorted.back(), double(frames) / total);
    const StreamDelays d = s.delays();
    std::printf("  a frame waits for: resampler %.1f ms, features %.1f ms, regression look-ahead %d frames, hold %d, "
                "post-filter %d: %.1f ms in all\n",
                1000 * d.resamplerSeconds, 1000.0 * d.featureSamples / kAnalysisRate, d.lookaheadFrames, d.holdFrames,
                d.postfilterFrames, 1000 * d.totalSeconds());
    return 0;
}

int lookahead(const std::string& dir, const std::string& outDir, const std::vector<std::string>& lookaheads) {
    const ExperimentFolder folder = openExperimentFolder(dir);
    const ModelSet models = loadModels(folder.paths.models());
    const MotionTrack templ = folder.truth(kTest);
    // Whole-take features cut into the test pieces, as the pipeline does (cutPieces); the
    // embedders run on each piece's own waveform frames, as the pipeline's do (a float net's
    // last n % 4 columns depend on the batch, streaming.h).
    std::vector<Eigen::MatrixXf> mfcc, wave;
    for (const TakeSpec& t : folder.takes) {
        const SpeechAudio a = loadSpeech(t.audio);
        mfcc.push_back(mfcc39(a.analysis));
        wave.push_back(waveformFrames(a.analysis));
    }
    auto pieceFeatures = [&](const std::string& reg, const ExperimentPiece& p) -> Eigen::MatrixXf {
        if (reg == "mfcc") return mfcc[std::size_t(p.take)].middleCols(p.start, p.frames);
        return models.embedders.at(reg).embed(wave[std::size_t(p.take)].middleCols(p.start, p.frames));
    };
    for (const std::string& text : lookaheads) {
        const int L = std::atoi(text.c_str());
        for (const std::string& reg : regressionIds())
            for (int pf = 0; pf < 2; ++pf) {
                MotionTrack track = templ;
                Eigen::Index row = 0;
                for (const ExperimentPiece& p : folder.pieces) {
                    if (p.split != kTest) continue;
                    const Eigen::MatrixXf f = pieceFeatures(reg, p);
                    Eigen::MatrixXf m = predictWithLookahead(models.regressors.at(reg), f, L);
                    if (pf) m = models.postfilter.apply(m);
                    track.rotvec.middleCols(row, p.frames) = m.cast<double>();
                    row += p.frames;
                }
                const std::string path = outDir + "/" + systemId(reg, pf == 1) + "_L" + text + ".csv";
                writeMotionCsv(path, track);
                std::printf("%s\n", path.c_str());
            }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "speed" && argc == 6) return speed(argv[2], argv[3], std::atoi(argv[4]), splitList(argv[5]));
        if (mode == "lookahead" && argc == 5) return lookahead(argv[2], argv[3], splitList(argv[4]));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "stream_bench: %s\n", e.what());
        return 2;
    }
    std::fprintf(stderr,
                 "usage: stream_bench speed DIR AUDIO RATE SYSTEMS | stream_bench lookahead DIR OUT L,...\n");
    return 1;
}
