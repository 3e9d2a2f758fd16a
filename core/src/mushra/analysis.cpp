// MUSHRA analysis: post-screening, per-condition summaries, pairwise tests, the boxplot and
// report.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "headmotion/systems.h"
#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "headmotion/plot.h"
#include "headmotion/table.h"

namespace headmotion::mushra {
namespace {

std::string num(double v, const char* format = "%.10g") {
    if (!std::isfinite(v)) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}
std::string shown(double v, const char* format = "%.1f") { return std::isfinite(v) ? num(v, format) : "—"; }

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string mdEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '|' || c == '*' || c == '_' || c == '`' || c == '\\') out += '\\';
        out += c == '\n' || c == '\r' ? ' ' : c;
    }
    return out;
}

std::string pText(double p) {
    if (p < 1e-4) return num(p, "%.2e");
    return num(p, "%.4f");
}

}  // namespace

std::string conditionLabel(const std::string& c) {
    if (c == "reference") return "Ground truth";
    if (c == "anchor") return "Anchor";
    return systemLabel(c);
}

Analysis analyse(const std::vector<Rating>& ratings, const Manifest& manifest) {
    Analysis a;
    std::set<std::string> files;
    for (const Rating& r : ratings)
        if (files.insert(r.file).second) a.files.push_back(r.file);
    std::vector<std::string> people;
    std::map<std::string, std::size_t> personIndex;
    for (const Rating& r : ratings)
        if (personIndex.emplace(r.participant, people.size()).second) people.push_back(r.participant);
    a.participants = long(people.size());

    const bool hasReference = std::find(manifest.conditions.begin(), manifest.conditions.end(), "reference") != manifest.conditions.end();
    std::map<std::string, std::set<std::string>> trials;
    std::map<std::string, long> below;
    std::map<std::string, std::set<double>> values;
    std::map<std::string, long> count;
    for (const Rating& r : ratings) {
        trials[r.participant].insert(r.trialId);
        values[r.participant].insert(r.score);
        ++count[r.participant];
        if (manifest.entries[manifest.byId.at(r.stimulus)].condition == "reference" && r.score < 90) ++below[r.participant];
    }
    std::set<std::string> excluded;
    for (const std::string& p : people) {
        ScreeningRow row;
        row.participant = p;
        row.trials = long(trials[p].size());
        row.ratings = count[p];
        row.referenceBelow90 = below[p];
        row.allEqual = row.ratings >= 2 && values[p].size() == 1;
        const bool referenceRule = hasReference && double(row.referenceBelow90) > 0.15 * double(row.trials);
        char value[32];
        std::snprintf(value, sizeof value, "%g", *values[p].begin());
        if (row.allEqual && *values[p].begin() == kSliderStart)
            row.reason = "not watched: all " + std::to_string(row.ratings) + " ratings at the slider's start (" + value + ")";
        else if (row.allEqual)
            row.reason = "not rated: all " + std::to_string(row.ratings) + " ratings are " + value;
        else if (referenceRule)
            row.reason = "hidden reference below 90 in " + std::to_string(row.referenceBelow90) + " of " + std::to_string(row.trials) + " trials";
        row.excluded = !row.reason.empty();
        if (row.excluded) excluded.insert(p);
        a.screening.push_back(row);
    }
    if (excluded.size() == people.size() && !people.empty()) {
        a.screeningRemovedEveryone = true;
        excluded.clear();
    }
    a.kept = long(people.size() - excluded.size());

    // (participant, trial) -> condition -> score, kept participants only.
    std::map<std::pair<std::string, std::string>, std::map<std::string, double>> cells;
    for (const Rating& r : ratings) {
        if (excluded.count(r.participant)) continue;
        const std::string& c = manifest.entries[manifest.byId.at(r.stimulus)].condition;
        a.scores[c].push_back(r.score);
        cells[{r.participant, r.trialId}][c] = r.score;
    }
    for (const std::string& c : manifest.conditions) a.conditions.push_back(summarise(c, a.scores[c]));

    for (std::size_t i = 0; i < manifest.conditions.size(); ++i)
        for (std::size_t j = i + 1; j < manifest.conditions.size(); ++j) {
            PairTest t;
            t.a = manifest.conditions[i];
            t.b = manifest.conditions[j];
            std::vector<double> d;
            for (const auto& [key, byCondition] : cells) {
                const auto ia = byCondition.find(t.a), ib = byCondition.find(t.b);
                if (ia != byCondition.end() && ib != byCondition.end()) d.push_back(ia->second - ib->second);
            }
            t.test = wilcoxonSignedRank(d);
            t.medianDifference = summarise("", d).median;
            a.pairs.push_back(t);
        }
    std::vector<double> p;
    for (const PairTest& t : a.pairs) p.push_back(t.test.p);
    const std::vector<double> adjusted = holm(p);
    for (std::size_t k = 0; k < a.pairs.size(); ++k) a.pairs[k].pHolm = adjusted[k];
    return a;
}

void writeAnalysis(const std::string& dir, const Analysis& a) {
    ensureDirectory(dir);

    BoxPlot box;
    box.title = "MUSHRA scores (" + std::to_string(a.kept) + " participant(s))";
    box.yLabel = "score";
    box.yMin = 0;
    box.yMax = 100;
    for (const ConditionSummary& s : a.conditions) {
        const std::string label = conditionLabel(s.condition);
        box.names.push_back(label);
        const auto it = a.scores.find(s.condition);
        box.samples.push_back(it == a.scores.end() ? std::vector<double>{} : it->second);
        box.colours[label] = seriesColour(s.condition == "reference" ? "gt" : s.condition == "anchor" ? "chance" : s.condition);
    }
    box.xLabel = "condition";
    writeFigure(dir + "/boxplot", drawBoxPlot(box, {2 * kColumnWidth + 8, 200}));

    writeFileAtomically(dir + "/summary.csv", [&](std::ostream& o) {
        o << "condition,n,median,median_low,median_high,mean,mean_low,mean_high,sd\n";
        for (const ConditionSummary& s : a.conditions)
            o << s.condition << ',' << s.n << ',' << num(s.median) << ',' << num(s.medianCi.low) << ',' << num(s.medianCi.high) << ','
              << num(s.mean) << ',' << num(s.meanCi.low) << ',' << num(s.meanCi.high) << ',' << num(s.sd) << '\n';
    });
    writeFileAtomically(dir + "/wilcoxon.csv", [&](std::ostream& o) {
        o << "a,b,n,statistic,p,p_holm,method,median_difference\n";
        for (const PairTest& t : a.pairs)
            o << t.a << ',' << t.b << ',' << t.test.n << ',' << num(t.test.statistic) << ',' << num(t.test.p, "%.12g") << ','
              << num(t.pHolm, "%.12g") << ',' << (t.test.exact ? "exact" : "normal") << ',' << num(t.medianDifference) << '\n';
    });
    writeFileAtomically(dir + "/screening.csv", [&](std::ostream& o) {
        o << "participant,trials,ratings,reference_below_90,all_equal,excluded,reason\n";
        for (const ScreeningRow& r : a.screening)
            o << csvField(r.participant) << ',' << r.trials << ',' << r.ratings << ',' << r.referenceBelow90 << ',' << (r.allEqual ? 1 : 0) << ','
              << (r.excluded ? 1 : 0) << ',' << csvField(r.reason) << '\n';
    });

    std::ostringstream md;
    md << "# MUSHRA results\n\n";
    md << "Ratings: ";
    for (std::size_t i = 0; i < a.files.size(); ++i) md << (i ? ", " : "") << "`" << a.files[i] << "`";
    md << ". " << a.participants << " participant(s), " << a.kept << " kept after post-screening.\n\n";
    md << "![boxplot](boxplot.png)\n\nMUSHRA scores (0-100) per condition over the kept participants' trials: median line, "
          "quartile box, whiskers at 1.5 IQR, outliers as rings. ([PDF](boxplot.pdf), [SVG](boxplot.svg))\n\n";
    md << "## Post-screening\n\nITU-R BS.1534-3: a participant who rated the hidden reference (the ground truth) below 90 in more than "
          "15 % of their trials is excluded. So is a session whose ratings are all the same value: all at the slider's start (0) means "
          "the videos were not watched, since HEMVIP lets a session through without playing or rating anything.\n\n";
    md << "| participant | trials | ratings | reference < 90 | excluded | why |\n|---|---|---|---|---|---|\n";
    for (const ScreeningRow& r : a.screening)
        md << "| " << mdEscape(r.participant) << " | " << r.trials << " | " << r.ratings << " | " << r.referenceBelow90 << " | "
           << (r.excluded ? "**yes**" : "no") << " | " << mdEscape(r.reason) << " |\n";
    std::vector<std::string> out;
    for (const ScreeningRow& r : a.screening)
        if (r.excluded) out.push_back(r.participant);
    md << "\n";
    if (a.screeningRemovedEveryone)
        md << "**Every participant failed the post-screening; the statistics below use all of them.**\n\n";
    else if (out.empty())
        md << "Nobody was excluded.\n\n";
    else {
        md << "Excluded: ";
        for (std::size_t i = 0; i < out.size(); ++i) md << (i ? ", " : "") << mdEscape(out[i]);
        md << ".\n\n";
    }
    md << "## Scores per condition\n\n";
    md << "Median with its distribution-free 95 % interval (order statistics x_(k), x_(n+1-k), k from Binomial(n, 1/2)); mean with its "
          "95 % t interval.\n\n";
    md << "| condition | n | median | 95 % interval | mean | 95 % interval | SD |\n|---|---|---|---|---|---|---|\n";
    for (const ConditionSummary& s : a.conditions)
        md << "| " << conditionLabel(s.condition) << " | " << s.n << " | " << shown(s.median) << " | [" << shown(s.medianCi.low) << ", "
           << shown(s.medianCi.high) << "] | " << shown(s.mean) << " | [" << shown(s.meanCi.low) << ", " << shown(s.meanCi.high) << "] | "
           << shown(s.sd) << " |\n";
    md << "\n## Pairwise Wilcoxon signed-rank tests\n\n";
    md << "Paired by (participant, trial), two-sided, as scipy.stats.wilcoxon's defaults (scipy 1.10): zeros dropped (\"wilcox\"), exact "
          "distribution when there are at most 50 pairs and no zero difference, else the normal approximation with the tie "
          "correction and no continuity correction. Holm's correction over all "
       << a.pairs.size() << " pairs; * = significant at 0.05 after correction.\n\n";
    md << "| A | B | pairs | median A−B | W | p | p (Holm) | method |\n|---|---|---|---|---|---|---|---|\n";
    for (const PairTest& t : a.pairs)
        md << "| " << conditionLabel(t.a) << " | " << conditionLabel(t.b) << " | " << t.test.n << " | " << shown(t.medianDifference) << " | "
           << shown(t.test.statistic) << " | " << pText(t.test.p) << " | " << pText(t.pHolm) << (t.pHolm < 0.05 ? " *" : "") << " | "
           << (t.test.exact ? "exact" : "normal") << " |\n";
    const std::string text = md.str();
    writeFileAtomically(dir + "/report.md", [&](std::ostream& o) { o << text; });
}

}  // namespace headmotion::mushra
