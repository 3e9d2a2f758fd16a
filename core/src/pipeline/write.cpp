// Predict every piece, and write a results folder (pipeline.h).
#include <filesystem>

#include "headmotion/pipeline.h"
#include "headmotion/systems.h"
#include "headmotion/table.h"

namespace headmotion {

namespace fs = std::filesystem;

std::vector<std::string> evaluatedSystems() {
    std::vector<std::string> out;
    for (const std::string& id : regressionIds())
        for (int pf = 0; pf < 2; ++pf) out.push_back(systemId(id, pf == 1));
    return out;
}

std::vector<ScoredStretch> predictPieces(const std::vector<Piece>& pieces, const ModelSet& models, const CccaeTraining& cccae,
                                         int threads) {
    std::vector<ScoredStretch> out;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        const Piece& p = pieces[i];
        ScoredStretch s;
        s.split = p.split;
        s.take = p.take;
        s.start = p.start;
        s.truth = p.motion.cast<double>();
        s.speaking = p.speaking;
        for (int f = 0; f < kTable1FeatureCount; ++f) s.features[std::size_t(f)] = &(p.*table1Members()[std::size_t(f)]);
        for (const std::string& id : regressionIds())
            for (int pf = 0; pf < 2; ++pf) {
                Eigen::MatrixXf m;
                if (id == "cccae") {
                    m = pf ? cccae.postfiltered[i] : cccae.predictions[i];
                } else {
                    m = models.regressors.at(id).predict(p.*regressionInput(findSystem(id)->feature), threads);
                    if (pf) m = models.postfilter.apply(m, threads);
                }
                s.predictions.emplace_back(systemId(id, pf == 1), m.cast<double>());
            }
        out.push_back(std::move(s));
    }
    return out;
}

MotionTrack splitTrack(const std::vector<ScoredStretch>& stretches, int split, const std::string& system) {
    MotionTrack c;
    Eigen::Index n = 0;
    for (const ScoredStretch& s : stretches)
        if (s.split == split) n += s.frames();
    c.rotvec.resize(3, n);
    c.hasSpeaking = c.hasTake = true;
    Eigen::Index j = 0;
    for (const ScoredStretch& s : stretches) {
        if (s.split != split) continue;
        c.rotvec.middleCols(j, s.frames()) = system.empty() ? s.truth : s.prediction(system);
        c.speaking.insert(c.speaking.end(), s.speaking.begin(), s.speaking.end());
        for (Eigen::Index i = 0; i < s.frames(); ++i) {
            c.time.push_back(double(s.start + i) / kFrameRate);
            c.take.push_back(s.take);
        }
        j += s.frames();
    }
    return c;
}

ExperimentRecord experimentRecord(const ExperimentOptions& options, const ExperimentConfig& config,
                                  const std::vector<ScoredStretch>& stretches) {
    ExperimentRecord r;
    r.config = config;
    r.commandLine = options.commandLine;
    r.split = options.split.text;
    for (const auto& t : options.takes)
        r.takes.push_back({fs::absolute(t.audio).lexically_normal().string(), fs::absolute(t.motion).lexically_normal().string(),
                           t.segments.empty() ? "" : fs::absolute(t.segments).lexically_normal().string()});
    for (int split = 0; split < kSplitCount; ++split)
        for (const ScoredStretch& s : stretches)
            if (s.split == split) r.pieces.push_back({s.split, s.take, s.start, s.frames(), s.fold});
    return r;
}

void writeExperimentFolder(const std::string& dir, const ExperimentRecord& record, const ExperimentResults& results,
                           const std::vector<ScoredStretch>& stretches, const ModelSet* models) {
    const ExperimentPaths files{dir};
    ensureDirectory(files.predictionsDir());
    std::vector<std::string> systems;
    if (!stretches.empty())
        for (const auto& [name, m] : stretches.front().predictions) systems.push_back(name);
    for (int s = 0; s < kSplitCount; ++s) {
        if (!record.hasSplit(s)) continue;
        writeMotionCsv(files.truth(s), splitTrack(stretches, s, ""));
        for (const std::string& system : systems) writeMotionCsv(files.prediction(system, s), splitTrack(stretches, s, system));
    }
    if (models) saveModels(files.models(), *models);
    writeFileAtomically(files.config(), [&](std::ostream& o) { o << recordJson(record); });
    writeResultTables(dir, results);
    writeFigures(files.figuresDir(), results);
    writeReportMarkdown(files.report(), results);
}

}  // namespace headmotion
