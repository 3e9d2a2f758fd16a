// headmotion mushra-analyze: participants' ratings (our page's CSV, webMUSHRA's mushra.csv or
// HEMVIP's JSON export, told apart by content) + the stimulus manifest ->
// post-screening, summaries, pairwise Wilcoxon tests with Holm's correction, the boxplot and
// report.md. Everything is read and checked before anything is written.
#include <cstdio>

#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/mushra.h"

namespace headmotion::cli {
namespace {

int runMushraAnalyze(const Args& args) {
    const std::vector<std::string> files = args.all("ratings");
    if (files.empty()) args.fail("give at least one --ratings FILE");
    const std::string out = args.get("out");
    const mushra::Manifest manifest = mushra::readManifest(args.get("manifest"));
    const std::vector<mushra::Rating> ratings = mushra::readRatings(files, manifest);
    const mushra::Analysis analysis = mushra::analyse(ratings, manifest);
    mushra::writeAnalysis(out, analysis);
    std::printf("%ld rating(s) from %ld participant(s), %ld kept after post-screening\n", long(ratings.size()), analysis.participants, analysis.kept);
    for (const mushra::ScreeningRow& r : analysis.screening)
        if (r.excluded) std::printf("excluded %s: %s\n", r.participant.c_str(), r.reason.c_str());
    if (analysis.screeningRemovedEveryone) std::printf("warning: every participant failed post-screening; statistics use all of them\n");
    for (const mushra::ConditionSummary& s : analysis.conditions)
        std::printf("  %-14s n %4ld  median %5.1f  mean %5.1f\n", mushra::conditionLabel(s.condition).c_str(), s.n, s.median, s.mean);
    std::printf("%s/report.md, boxplot.pdf/.svg/.png, summary.csv, wilcoxon.csv, screening.csv\n", out.c_str());
    return 0;
}

}  // namespace

Command mushraAnalyzeCommand() {
    return {{"mushra-analyze",
             "MUSHRA ratings -> boxplot, medians/means with 95% intervals, Wilcoxon + Holm, post-screening, report.md",
             {
                 {"ratings", "FILE",
                  "ratings: the test page's CSV, webMUSHRA's mushra.csv or HEMVIP's export (output.json)", true},
                 {"manifest", "STIM/manifest.csv", "the manifest written by headmotion mushra"},
                 {"out", "DIR", "output folder (report.md, boxplot.pdf/.svg/.png, summary.csv, wilcoxon.csv, screening.csv)"},
             }},
            runMushraAnalyze};
}

}  // namespace headmotion::cli
