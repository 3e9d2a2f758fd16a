// Text CSV (RFC 4180 quoting) for the manifest and the participants' ratings (our page's and
// webMUSHRA's), with the checks every rating passes; HEMVIP's JSON export is in hemvip.cpp.
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "headmotion/table.h"
#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "internal.h"

namespace headmotion::mushra {
namespace {

struct Record {
    long line = 0;
    std::vector<std::string> fields;
};

constexpr std::size_t kMaxBytes = std::size_t(256) << 20;

// Records of a CSV text; blank lines and lines starting with '#' are skipped.
std::vector<Record> parseRecords(const std::string& text, const std::string& name) {
    std::vector<Record> out;
    std::size_t i = 0;
    long line = 1;
    if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // UTF-8 BOM (spreadsheets)
    while (i < text.size()) {
        if (text[i] == '\n' || text[i] == '\r') {
            if (text[i] == '\n') ++line;
            ++i;
            continue;
        }
        if (text[i] == '#') {
            while (i < text.size() && text[i] != '\n') ++i;
            continue;
        }
        Record r;
        r.line = line;
        std::string field;
        bool quoted = false, wasQuoted = false;
        for (;;) {
            if (i >= text.size()) {
                if (quoted) failInput(name, atLine(r.line), "a quoted field is not closed");
                r.fields.push_back(field);
                break;
            }
            const char c = text[i];
            if (quoted) {
                if (c == '"') {
                    if (i + 1 < text.size() && text[i + 1] == '"') {
                        field += '"';
                        i += 2;
                    } else {
                        quoted = false;
                        ++i;
                    }
                } else {
                    if (c == '\n') ++line;
                    field += c;
                    ++i;
                }
                continue;
            }
            if (c == '"' && field.empty() && !wasQuoted) {
                quoted = wasQuoted = true;
                ++i;
            } else if (c == ',') {
                r.fields.push_back(field);
                field.clear();
                wasQuoted = false;
                ++i;
            } else if (c == '\n' || c == '\r') {
                r.fields.push_back(field);
                if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
                ++i;
                ++line;
                break;
            } else if (wasQuoted) {
                failInput(name, atLine(line), "text after a closing quote");
            } else {
                field += c;
                ++i;
            }
        }
        out.push_back(std::move(r));
    }
    return out;
}

std::string trim(const std::string& s) {
    const std::size_t a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::map<std::string, long> headerIndex(const Record& header) {
    std::map<std::string, long> index;
    for (std::size_t c = 0; c < header.fields.size(); ++c) index.emplace(trim(header.fields[c]), long(c));
    return index;
}

}  // namespace

namespace detail {

bool parseNumber(const std::string& text, double& value) {
    const std::string t = trim(text);
    if (t.empty()) return false;
    char* end = nullptr;
    value = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(value);
}

double checkedScore(const std::string& text, const std::string& file, const std::string& place, const std::string& field) {
    double score = 0;
    if (!parseNumber(text, score)) failInput(file, place, field + " '" + text + "' is not a number");
    if (score < 0 || score > 100) failInput(file, place, field + " " + trim(text) + " is outside 0-100");
    return score;
}

void checkStimulus(Rating& x, const Manifest& manifest, const std::string& stimulusPlace, const std::string& trialPlace) {
    if (x.stimulus == "reference") {
        const auto ref = manifest.referenceOf.find(x.trialId);
        if (ref == manifest.referenceOf.end())
            failInput(x.file, trialPlace, "stimulus 'reference' (webMUSHRA's hidden reference) but trial '" + x.trialId + "' has none in " + manifest.path);
        x.stimulus = ref->second;
    }
    const auto it = manifest.byId.find(x.stimulus);
    if (it == manifest.byId.end()) failInput(x.file, stimulusPlace, "unknown stimulus '" + x.stimulus + "' (not in " + manifest.path + ")");
    const ManifestEntry& e = manifest.entries[it->second];
    if (e.trialId != x.trialId)
        failInput(x.file, trialPlace, "trial_id '" + x.trialId + "' but stimulus " + x.stimulus + " belongs to trial '" + e.trialId + "'");
}

}  // namespace detail

using detail::parseNumber;

Manifest readManifest(const std::string& path) {
    const std::vector<Record> records = parseRecords(readTextFile(path, kMaxBytes, "ratings or manifest"), path);
    if (records.empty()) failInput(path, "", "empty: not a manifest");
    const auto index = headerIndex(records[0]);
    for (const char* need : {"id", "file", "group", "trial", "trial_id", "condition"})
        if (!index.count(need)) failInput(path, atLine(records[0].line), std::string("missing column '") + need + "'");
    Manifest m;
    m.path = path;
    std::set<std::string> conditions;
    for (std::size_t r = 1; r < records.size(); ++r) {
        const Record& rec = records[r];
        if (rec.fields.size() != records[0].fields.size())
            failInput(path, atLine(rec.line),
                      std::to_string(rec.fields.size()) + " fields, the header has " + std::to_string(records[0].fields.size()));
        auto get = [&](const char* c) { return trim(rec.fields[std::size_t(index.at(c))]); };
        ManifestEntry e;
        e.id = get("id");
        e.file = get("file");
        e.trialId = get("trial_id");
        e.condition = get("condition");
        double g = 0, t = 0;
        if (!parseNumber(get("group"), g) || g < 1 || g != std::floor(g) || g > 1e6) failInput(path, atField(rec.line, index.at("group") + 1), "group is not a positive integer");
        if (!parseNumber(get("trial"), t) || t < 1 || t != std::floor(t) || t > 1e6) failInput(path, atField(rec.line, index.at("trial") + 1), "trial is not a positive integer");
        e.group = int(g);
        e.trial = int(t);
        if (e.id.empty() || e.condition.empty() || e.trialId.empty()) failInput(path, atLine(rec.line), "empty id, trial_id or condition");
        if (m.byId.count(e.id)) failInput(path, atLine(rec.line), "stimulus id '" + e.id + "' appears twice");
        m.byId[e.id] = m.entries.size();
        if (conditions.insert(e.condition).second) m.conditions.push_back(e.condition);
        if (e.condition == "reference") m.referenceOf[e.trialId] = e.id;
        m.entries.push_back(std::move(e));
    }
    if (m.entries.empty()) failInput(path, "", "no stimuli");
    return m;
}

// A JSON text (after blanks and a BOM) is a HEMVIP export; CSV never starts with '[' or '{'.
static bool looksLikeJson(const std::string& text) {
    std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    while (i < text.size() && std::isspace((unsigned char)text[i])) ++i;
    return i < text.size() && (text[i] == '[' || text[i] == '{');
}

std::vector<Rating> parseRatings(const std::string& text, const std::string& name, const Manifest& manifest) {
    if (looksLikeJson(text)) return parseHemvipExport(text, name, manifest);
    const std::vector<Record> records = parseRecords(text, name);
    if (records.empty()) failInput(name, "", "empty: no header row");
    const auto index = headerIndex(records[0]);
    std::string missing;
    for (const char* need : {"session_test_id", "trial_id", "rating_stimulus", "rating_score", "rating_time", "rating_comment"})
        if (!index.count(need)) missing += std::string(missing.empty() ? "" : ", ") + "'" + need + "'";
    if (!missing.empty())
        failInput(name, atLine(records[0].line),
                  "missing column " + missing + " (the formats read: the test page's ratings CSV and webMUSHRA's mushra.csv, columns " +
                      "session_test_id,trial_id,rating_stimulus,rating_score,rating_time,rating_comment[,session_uuid]; HEMVIP's " +
                      "export, a JSON list of sessions)");
    // webMUSHRA's service/write.php adds session_uuid, one per participant's session, and puts
    // the test's id in session_test_id; our page has no uuid and puts the participant there.
    const bool haveUuid = index.count("session_uuid") > 0;
    const char* participantColumn = haveUuid ? "session_uuid" : "session_test_id";
    std::map<std::pair<std::string, std::string>, long> seenInFile;  // (participant, stimulus) -> line
    std::vector<Rating> out;
    for (std::size_t r = 1; r < records.size(); ++r) {
        const Record& rec = records[r];
        if (rec.fields.size() != records[0].fields.size())
            failInput(name, atLine(rec.line),
                      std::to_string(rec.fields.size()) + " fields, the header has " + std::to_string(records[0].fields.size()));
        auto get = [&](const char* c) { return rec.fields[std::size_t(index.at(c))]; };
        auto place = [&](const char* c) { return atField(rec.line, index.at(c) + 1); };
        Rating x;
        x.file = name;
        x.line = rec.line;
        x.participant = trim(get(participantColumn));
        x.trialId = trim(get("trial_id"));
        x.stimulus = trim(get("rating_stimulus"));
        x.comment = get("rating_comment");
        if (x.participant.empty()) failInput(name, place(participantColumn), std::string("empty ") + participantColumn + " (the participant)");
        x.score = detail::checkedScore(get("rating_score"), name, place("rating_score"));
        const std::string time = trim(get("rating_time"));
        if (!time.empty() && (!parseNumber(time, x.timeMs) || x.timeMs < 0)) failInput(name, place("rating_time"), "rating_time '" + time + "' is not a duration");
        detail::checkStimulus(x, manifest, place("rating_stimulus"), place("trial_id"));
        // Older webMUSHRA writes no session_uuid and the test's id, not the participant, in
        // session_test_id: a file of several sessions then looks like one participant twice.
        const auto [first, fresh] = seenInFile.emplace(std::make_pair(x.participant, x.stimulus), rec.line);
        if (!fresh && !haveUuid)
            failInput(name, atLine(rec.line),
                      "duplicate: session_test_id '" + x.participant + "' already rated stimulus " + x.stimulus + " (line " +
                          std::to_string(first->second) + "); with no session_uuid column the participant is session_test_id, " +
                          "which older webMUSHRA sets to the test's id for every participant (use a webMUSHRA whose write.php adds " +
                          "session_uuid)");
        out.push_back(std::move(x));
    }
    if (out.empty()) failInput(name, "", "no ratings");
    return out;
}

std::vector<Rating> readRatings(const std::vector<std::string>& files, const Manifest& manifest) {
    if (files.empty()) throw UsageError("mushra-analyze: give at least one --ratings file");
    std::vector<Rating> all;
    std::map<std::pair<std::string, std::string>, const Rating*> seen;
    std::vector<std::vector<Rating>> perFile;
    for (const std::string& f : files) perFile.push_back(parseRatings(readTextFile(f, kMaxBytes, "ratings or manifest"), f, manifest));
    for (auto& v : perFile)
        for (Rating& r : v) all.push_back(std::move(r));
    for (const Rating& r : all) {
        const auto [it, fresh] = seen.emplace(std::make_pair(r.participant, r.stimulus), &r);
        if (!fresh)
            failInput(r.file, atLine(r.line),
                      "duplicate: participant '" + r.participant + "' already rated stimulus " + r.stimulus + " (" + it->second->file + " line " +
                          std::to_string(it->second->line) + ")");
    }
    return all;
}

}  // namespace headmotion::mushra
