// What the GUI shows, without any GL: the systems' motion tracks (ground truth first), the
// speaking mask, the take's audio and the metrics derived from them (SD per axis, local CCA
// over time against the ground truth).
//
//   Session s = loadExperiment("out/experiment", "");   // InputError naming the file on bad input
//   addMotion(s, "cccae", "cccae.csv");                 // one more head
//   computeMetrics(s);                                   // after the tracks change
#pragma once
#include <string>
#include <vector>

#include "assets.h"
#include "headmotion/audio.h"
#include "headmotion/metrics.h"

namespace headmotion::gui {

struct SystemTrack {
    render::MotionClip clip;   // name, times, rotvecs
    bool visible = true;
    MotionSd sd;               // of the speaking frames
    std::vector<double> ccaTimes, ccaScores;  // local CCA per window against the ground truth
    double ccaMean = 0;
};

struct Session {
    std::string folder;                   // the experiment folder, if one was opened
    std::vector<SystemTrack> systems;     // systems[0] is the reference (ground truth)
    std::vector<uint8_t> speaking;        // per ground-truth row
    SpeechAudio audio;                    // empty when there is none
    std::vector<float> jaw;               // jawOpen at 100 Hz from the audio's start
    double start = 0, end = 0;            // the span the timeline covers, seconds
    bool hasAudio() const { return audio.analysis.rate > 0; }
    float jawAt(double t) const;
};

// DIR/groundtruth_<split>.csv and every DIR/predictions/*_<split>.csv; the audio named by
// DIR/config.json (keys "audio" or takes[0].audio), else the take retrain.h's experimentTakeAudio names
// (config.json "takes" or log.txt), else `audioPath` ("" for none).
Session loadExperiment(const std::string& dir, const std::string& audioPath, const std::string& split = "test");
// A track from a CSV (time,rx,ry,rz[,speaking]); the first one added becomes the reference and
// gives the speaking mask when it has that column.
void addMotion(Session& session, const std::string& name, const std::string& path);
void setAudio(Session& session, const std::string& path);
// SD and local CCA (3 s windows every 0.5 s) of each system over the speaking frames.
void computeMetrics(Session& session);

}  // namespace headmotion::gui
