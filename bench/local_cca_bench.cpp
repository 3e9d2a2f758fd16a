// Power of the three local-CCA definitions (metrics.h LocalCcaFit): planted systems of known
// coupling strength scored against a track, with and without a lag, against each definition's
// own chance. Run by bench/local_cca_bench.sh; results in bench/RESULTS.md.
//
//   local_cca_bench [--seeds S] [--minutes M] [MOTION.bvh|.csv ...]
//
// Each track (a real take given on the command line, and two generated ones: smooth 3-d motion
// low-passed at 0.5 Hz and at 2 Hz, M minutes each) is cut 70 / 30: the first part is the
// training split of the 'train' fit, the second is scored. A planted system at strength w is
//   pred = R · (w · truth(t − lag) + (1 − w) · truth(t − s))
// with s a circular shift between a quarter and three quarters of the track (unrelated motion of
// the same smoothness) and R a random rotation (the system need not share the truth's axes),
// both drawn per seed. Every frame is scored (no speaking mask). For each definition, track,
// lag and w: the mean score over seeds, its distance from chance in chance SDs, and how often it
// clears the chance 95th percentile.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "headmotion/metrics.h"
#include "headmotion/motion.h"
#include "headmotion/pooled.h"
#include "headmotion/seed.h"

using namespace headmotion;

namespace {

// Smooth 3-d motion: white noise through a two-pole low-pass at `hz`, scaled to 0.1 rad SD.
Eigen::MatrixXd smoothTrack(long frames, double hz, uint64_t seed) {
    Rng rng(seed, 0x7AC6);
    Eigen::MatrixXd x(3, frames);
    const double a = std::exp(-2 * M_PI * hz / kFrameRate);
    for (int d = 0; d < 3; ++d) {
        double s1 = 0, s2 = 0;
        for (long t = -2000; t < frames; ++t) {
            s1 = a * s1 + (1 - a) * rng.normal();
            s2 = a * s2 + (1 - a) * s1;
            if (t >= 0) x(d, t) = s2;
        }
    }
    for (int d = 0; d < 3; ++d) {
        const double mean = x.row(d).mean();
        const double sd = std::sqrt((x.row(d).array() - mean).square().mean());
        x.row(d) = ((x.row(d).array() - mean) * (0.1 / sd)).matrix();
    }
    return x;
}

Eigen::MatrixXd delayed(const Eigen::MatrixXd& x, int lag) {
    Eigen::MatrixXd y = x;
    for (long t = 0; t < x.cols(); ++t) y.col(t) = x.col(std::max<long>(0, t - lag));
    return y;
}

Eigen::Matrix3d randomRotation(Rng& rng) {
    Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    return q.normalized().toRotationMatrix();
}

struct Track {
    std::string name;
    Eigen::MatrixXd truth;
};

struct Cell {
    double score = 0, sds = 0;
    int cleared = 0;
};

}  // namespace

int main(int argc, char** argv) {
    int seeds = 10;
    double minutes = 10;
    std::vector<Track> tracks;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--seeds" && i + 1 < argc) seeds = std::atoi(argv[++i]);
        else if (a == "--minutes" && i + 1 < argc) minutes = std::atof(argv[++i]);
        else tracks.push_back({a.substr(a.find_last_of('/') + 1), loadMotion(a).rotvec});
    }
    const long frames = long(minutes * 60 * kFrameRate);
    tracks.push_back({"smooth 0.5 Hz", smoothTrack(frames, 0.5, 1)});
    tracks.push_back({"smooth 2 Hz", smoothTrack(frames, 2.0, 2)});
    const double strengths[] = {0.0, 0.2, 0.4, 0.6, 0.8};
    const int lags[] = {0, 20};
    std::printf("fit,track,frames_scored,windows,lag_frames,strength,mean_score,chance_mean,chance_sd,chance_p95,"
                "mean_distance_in_chance_sd,cleared_p95,seeds\n");
    for (const Track& tr : tracks) {
        const long n = tr.truth.cols(), cut = n * 7 / 10;
        const Eigen::MatrixXd truthTrain = tr.truth.leftCols(cut), truthTest = tr.truth.rightCols(n - cut);
        for (LocalCcaFit fit : kLocalCcaFits) {
            MetricOptions o;
            o.fit = fit;
            o.bootstrap = 1;
            const std::vector<Stretch> chanceTraining = {{&truthTrain, &truthTrain, nullptr}};
            std::vector<Stretch> chanceScored = {{&truthTest, &truthTest, nullptr, &chanceTraining}};
            const ChanceDistribution c = pooledChance(chanceScored, o);
            double var = 0;
            for (double v : c.values) var += (v - c.mean) * (v - c.mean);
            const double sd = std::sqrt(var / double(c.values.size() - 1));
            for (int lag : lags)
                for (double w : strengths) {
                    Cell cell;
                    int windows = 0;
                    for (int seed = 1; seed <= seeds; ++seed) {
                        Rng rng(uint64_t(seed), 0xB0DE);
                        const long shift = n / 4 + long(rng.uniformBelow(uint64_t(n / 2)));
                        const Eigen::Matrix3d r = randomRotation(rng);
                        const Eigen::MatrixXd pred = r * (w * delayed(tr.truth, lag) + (1 - w) * circularShift(tr.truth, shift));
                        const Eigen::MatrixXd predTrain = pred.leftCols(cut), predTest = pred.rightCols(n - cut);
                        const std::vector<Stretch> training = {{&predTrain, &truthTrain, nullptr}};
                        const LocalCcaSummary l = pooledLocalCca({{&predTest, &truthTest, nullptr, &training}}, o);
                        windows = int(l.windowScores.size());
                        cell.score += l.mean / seeds;
                        cell.sds += (l.mean - c.mean) / sd / seeds;
                        cell.cleared += l.mean > c.p95;
                    }
                    std::printf("%s,%s,%ld,%d,%d,%.1f,%.4f,%.4f,%.4f,%.4f,%.2f,%d,%d\n", localCcaFitName(fit), tr.name.c_str(), n - cut,
                                windows, lag, w, cell.score, c.mean, sd, c.p95, cell.sds, cell.cleared, seeds);
                    std::fflush(stdout);
                }
        }
    }
    return 0;
}
