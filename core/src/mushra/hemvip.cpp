// HEMVIP (github.com/jonepatr/hemvip), the MUSHRA tool made for video: one config per participant
// in its own format, the video URLs it plays, and its exported results read back. The formats
// are those its code reads and writes (docs/mushra.md names the files and commits): startup.js
// (page types generic/volume/video/finish, nested page arrays, a leading "random" shuffles one),
// VideoPage.js (stimuli as [id, url] pairs, question; each slider is named by the stimulus id and
// stored as a response {stimulus, score, time} of a trial {id: the page id, type: "video"}),
// DataSender.js and main.py (the session posted to remoteService "/save" is stored whole), and
// tools/export_data.py (a JSON array of those sessions).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <unordered_map>

#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "headmotion/table.h"
#include "internal.h"

namespace headmotion::mushra {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// HEMVIP does not lock "next" until every video is played (VideoPage.js has that commented out),
// so unlike our page's text this one asks rather than promises.
const char* kInstructions =
    "<p>You will see short videos of a talking head. Each page shows several animations of the same speech: the voice is the same, "
    "only the head motion differs.</p><p>Play every video to the end (you may replay them), then rate how natural the head motion "
    "looks with the speech on the video's slider, from 0 (bad) to 100 (excellent). One of the videos on each page is the real "
    "recorded motion; rate it as you see it.</p>";
const char* kQuestion = "How natural is the head motion with the speech?";
const char* kPageContent = "Play each video to the end, then move its slider: 0 is bad, 100 excellent.";

bool isHttpUrl(const std::string& s) {
    const std::size_t scheme = s.rfind("https://", 0) == 0 ? 8 : s.rfind("http://", 0) == 0 ? 7 : 0;
    return scheme > 0 && s.size() > scheme && std::none_of(s.begin(), s.end(), [](unsigned char c) { return c <= ' ' || c == 0x7f; });
}

// HEMVIP shows a page's stimuli in the order given (VideoPage.js does not shuffle them), so the
// order is the participant's own.
ordered_json videoPage(const std::string& trialId, const std::vector<const Stimulus*>& stimuli, const VideoUrls& urls) {
    ordered_json pairs = ordered_json::array();
    for (const Stimulus* s : stimuli) {
        const auto url = urls.find(s->id);
        if (url == urls.end()) throw UsageError("mushra: no video URL for stimulus " + s->id + " (" + s->file + ")");
        pairs.push_back(ordered_json::array({s->id, url->second}));
    }
    return {{"type", "video"}, {"id", trialId}, {"name", "Head motion"}, {"content", kPageContent}, {"question", kQuestion}, {"stimuli", pairs}};
}

// ---- where a value is in a JSON text ----------------------------------------------------------
// nlohmann/json 3.11 keeps no positions in its values, so lines come from a SAX walk over an
// iterator that counts the newlines the parser has read so far.

struct PathStep {
    bool isKey = false;
    std::string key;
    std::size_t index = 0;
};
using JsonPath = std::vector<PathStep>;

JsonPath operator/(JsonPath p, const std::string& key) {
    p.push_back({true, key, 0});
    return p;
}
JsonPath operator/(JsonPath p, std::size_t index) {
    p.push_back({false, "", index});
    return p;
}
std::string pathKey(const JsonPath& p) {
    std::string k;
    for (const PathStep& s : p) k += "/" + (s.isKey ? "k" + s.key : std::to_string(s.index));
    return k;
}

struct ReadState {
    long newlines = 0;
    char last = 0;
};

class CountingIterator {
public:
    using iterator_category = std::input_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;
    CountingIterator(const char* p, ReadState* state) : p_(p), state_(state) {}
    reference operator*() const { return *p_; }
    CountingIterator& operator++() {
        state_->last = *p_;
        if (*p_ == '\n') ++state_->newlines;
        ++p_;
        return *this;
    }
    CountingIterator operator++(int) {
        CountingIterator before = *this;
        ++*this;
        return before;
    }
    bool operator==(const CountingIterator& o) const { return p_ == o.p_; }
    bool operator!=(const CountingIterator& o) const { return p_ != o.p_; }

private:
    const char* p_;
    ReadState* state_;
};

// Calls onValue(path, line) where each value starts; onValue returns false to stop the walk.
class LineWalker : public nlohmann::json_sax<json> {
public:
    using OnValue = std::function<bool(const JsonPath&, long)>;
    LineWalker(const ReadState& state, OnValue onValue) : state_(state), onValue_(std::move(onValue)) {}
    bool null() override { return begin(false); }
    bool boolean(bool) override { return begin(false); }
    // The lexer knows a number has ended only when it has read the character after it.
    bool number_integer(number_integer_t) override { return begin(true); }
    bool number_unsigned(number_unsigned_t) override { return begin(true); }
    bool number_float(number_float_t, const string_t&) override { return begin(true); }
    bool string(string_t&) override { return begin(false); }
    bool binary(binary_t&) override { return begin(false); }
    bool start_object(std::size_t) override { return open(false); }
    bool key(string_t& k) override {
        frames_.back().key = k;
        return true;
    }
    bool end_object() override { return close(); }
    bool start_array(std::size_t) override { return open(true); }
    bool end_array() override { return close(); }
    bool parse_error(std::size_t, const std::string&, const json::exception&) override { return false; }

private:
    struct Frame {
        bool array = false;
        std::size_t next = 0, current = 0;
        std::string key;
    };
    bool begin(bool numberLookahead) {
        if (!frames_.empty() && frames_.back().array) frames_.back().current = frames_.back().next++;
        JsonPath path;
        for (const Frame& f : frames_) path.push_back({!f.array, f.array ? "" : f.key, f.current});
        const long line = 1 + state_.newlines - (numberLookahead && state_.last == '\n' ? 1 : 0);
        return onValue_(path, line);
    }
    bool open(bool array) {
        if (!begin(false)) return false;
        frames_.push_back({array, 0, 0, ""});
        return true;
    }
    bool close() {
        frames_.pop_back();
        return true;
    }
    const ReadState& state_;
    OnValue onValue_;
    std::vector<Frame> frames_;
};

void walkLines(const std::string& text, const LineWalker::OnValue& onValue) {
    ReadState state;
    LineWalker walker(state, onValue);
    json::sax_parse(CountingIterator(text.data(), &state), CountingIterator(text.data() + text.size(), &state), &walker);
}

long lineOf(const std::string& text, const JsonPath& target) {
    const std::string want = pathKey(target);
    long found = 1;
    walkLines(text, [&](const JsonPath& p, long line) {
        if (pathKey(p) != want) return true;
        found = line;
        return false;
    });
    return found;
}

bool isResponsesStep(const PathStep& s) { return s.isKey && s.key == "responses"; }

// Lines of every response object and its fields, and of every trial's id, in one walk: each
// rating keeps its line (duplicates are reported by line), so one walk per rating would cost
// the square of the export's size.
std::unordered_map<std::string, long> ratingLines(const std::string& text) {
    std::unordered_map<std::string, long> lines;
    walkLines(text, [&](const JsonPath& p, long line) {
        const std::size_t n = p.size();
        const bool response = n >= 2 && !p[n - 1].isKey && isResponsesStep(p[n - 2]);
        const bool field = n >= 3 && p[n - 1].isKey && !p[n - 2].isKey && isResponsesStep(p[n - 3]);
        const bool trialId = n >= 3 && p[n - 1].isKey && p[n - 1].key == "id" && !p[n - 2].isKey && p[n - 3].isKey && p[n - 3].key == "trials";
        if (response || field || trialId) lines.emplace(pathKey(p), line);
        return true;
    });
    return lines;
}

// ---- HEMVIP's export --------------------------------------------------------------------------

class ExportReader {
public:
    ExportReader(const std::string& text, const std::string& name, const Manifest& manifest)
        : text_(text), name_(name), manifest_(manifest) {}

    std::vector<Rating> read() {
        json root;
        try {
            root = json::parse(text_);
        } catch (const json::parse_error& e) {
            const std::size_t upTo = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text_.size());
            failInput(name_, atLine(1 + long(std::count(text_.begin(), text_.begin() + long(upTo), '\n'))), std::string("not valid JSON: ") + e.what());
        }
        lines_ = ratingLines(text_);
        std::vector<Rating> out;
        if (root.is_array()) {
            for (std::size_t i = 0; i < root.size(); ++i) readSession(root[i], JsonPath{} / i, out);
        } else if (root.is_object()) {
            readSession(root, {}, out);  // one session, as posted to /save
        } else {
            fail({}, "not a HEMVIP export: expected a JSON array of sessions (tools/export_data.py)");
        }
        if (out.empty()) failInput(name_, "", "no ratings: no trial of type \"video\" with responses");
        return out;
    }

private:
    [[noreturn]] void fail(const JsonPath& at, const std::string& what) const { failInput(name_, atLine(lineOf(text_, at)), what); }
    long line(const JsonPath& at) const {
        const auto it = lines_.find(pathKey(at));
        return it != lines_.end() ? it->second : lineOf(text_, at);
    }

    void readSession(const json& s, const JsonPath& at, std::vector<Rating>& out) const {
        if (!s.is_object()) fail(at, "a session must be a JSON object (one participant's results as HEMVIP's /save stored them)");
        const auto user = s.find("userId");
        if (user == s.end() || !user->is_string() || user->get<std::string>().empty())
            fail(at, "a session without a userId (the participant; HEMVIP sets it from PROLIFIC_PID)");
        const auto trials = s.find("trials");
        if (trials == s.end() || !trials->is_array()) fail(at, "the session of '" + user->get<std::string>() + "' has no \"trials\" array");
        for (std::size_t j = 0; j < trials->size(); ++j) readTrial((*trials)[j], at / "trials" / j, user->get<std::string>(), out);
    }

    void readTrial(const json& t, const JsonPath& at, const std::string& participant, std::vector<Rating>& out) const {
        if (!t.is_object()) fail(at, "a trial must be a JSON object");
        // Other page types (the GENEA branch's pairwise "videopc") hold no MUSHRA ratings.
        const auto type = t.find("type");
        if (type == t.end() || !type->is_string() || type->get<std::string>() != "video") return;
        const auto id = t.find("id");
        if (id == t.end() || !id->is_string() || id->get<std::string>().empty()) fail(at, "a \"video\" trial without an id (the trial_id)");
        const auto responses = t.find("responses");
        if (responses == t.end() || !responses->is_array()) fail(at, "trial '" + id->get<std::string>() + "' has no \"responses\" array");
        for (std::size_t k = 0; k < responses->size(); ++k)
            out.push_back(readResponse((*responses)[k], at / "responses" / k, participant, id->get<std::string>(), line(at / "id")));
    }

    Rating readResponse(const json& r, const JsonPath& at, const std::string& participant, const std::string& trialId, long trialLine) const {
        if (!r.is_object()) fail(at, "a response must be a JSON object {stimulus, score, time}");
        Rating x;
        x.file = name_;
        x.line = line(at);
        x.participant = participant;
        x.trialId = trialId;
        const auto stimulus = r.find("stimulus");
        if (stimulus == r.end() || !stimulus->is_string()) fail(at, "a response without a stimulus id");
        x.stimulus = stimulus->get<std::string>();
        // VideoPage.js stores the slider's value, which the DOM gives as a string ("73").
        const auto score = r.find("score");
        if (score == r.end() || score->is_null()) fail(at, "a response without a score");
        const std::string scoreText = score->is_string() ? score->get<std::string>() : score->dump();
        x.score = detail::checkedScore(scoreText, name_, atLine(line(at / "score")), "score");
        const auto time = r.find("time");
        if (time != r.end() && !time->is_null()) {
            const std::string t = time->is_string() ? time->get<std::string>() : time->dump();
            if (!detail::parseNumber(t, x.timeMs) || x.timeMs < 0) fail(at / "time", "time '" + t + "' is not a duration in ms");
        }
        const auto comment = r.find("comment");
        if (comment != r.end() && comment->is_string()) x.comment = comment->get<std::string>();
        detail::checkStimulus(x, manifest_, atLine(line(at / "stimulus")), atLine(trialLine));
        return x;
    }

    const std::string& text_;
    const std::string& name_;
    const Manifest& manifest_;
    std::unordered_map<std::string, long> lines_;
};

}  // namespace

// ---- video URLs -------------------------------------------------------------------------------

VideoUrls videoUrlsFromBase(const Design& d, const std::string& baseUrl) {
    std::string base = baseUrl;
    while (!base.empty() && base.back() == '/') base.pop_back();
    if (!isHttpUrl(base)) throw UsageError("mushra: --video-base-url needs an http:// or https:// URL without blanks, got '" + baseUrl + "'");
    VideoUrls urls;
    for (const Stimulus& s : d.stimuli) urls[s.id] = base + "/" + fs::path(s.file).filename().string();
    return urls;
}

VideoUrls readVideoUrls(const std::string& path, const Design& d) {
    const std::string text = readTextFile(path, std::size_t(64) << 20, "video URL map");
    const TextTable table = parseTextCsv(text, path);
    const long idColumn = table.column("id"), urlColumn = table.column("url");
    if (idColumn < 0 || urlColumn < 0)
        failInput(path, atLine(table.headerLine), std::string("missing column '") + (idColumn < 0 ? "id" : "url") + "' (a video URL map is a CSV with the columns id,url)");
    std::map<std::string, const Stimulus*> stimuli;
    for (const Stimulus& s : d.stimuli) stimuli[s.id] = &s;
    VideoUrls urls;
    std::map<std::string, long> firstLine;
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
        const long line = table.lines[r];
        const std::string& id = table.rows[r][std::size_t(idColumn)];
        const std::string& url = table.rows[r][std::size_t(urlColumn)];
        if (!stimuli.count(id))
            failInput(path, atField(line, idColumn + 1), "id '" + id + "' is not a stimulus of this design (the same --seed, --groups and --samples as the videos?)");
        const auto [first, fresh] = firstLine.emplace(id, line);
        if (!fresh) failInput(path, atField(line, idColumn + 1), "id " + id + " given twice (first on line " + std::to_string(first->second) + ")");
        if (!isHttpUrl(url)) failInput(path, atField(line, urlColumn + 1), "url '" + url + "' is not an http:// or https:// URL without blanks");
        urls[id] = url;
    }
    for (const Stimulus& s : d.stimuli)
        if (!urls.count(s.id)) failInput(path, "", "no row for stimulus " + s.id + " (" + s.file + ", trial " + s.trialId + ")");
    return urls;
}

// ---- configs ----------------------------------------------------------------------------------

std::string hemvipConfig(const Design& d, const ParticipantOrder& order, const VideoUrls& urls) {
    std::map<std::string, const Stimulus*> byId;
    for (const Stimulus& s : d.stimuli) byId[s.id] = &s;
    // The pages in the participant's own order (no "random" array: the order shown is the one
    // manifest.json records).
    ordered_json pages = ordered_json::array();
    pages.push_back({{"type", "generic"}, {"id", "instructions"}, {"name", "Instructions"}, {"content", kInstructions}});
    for (std::size_t t = 0; t < order.trialIds.size(); ++t) {
        std::vector<const Stimulus*> stimuli;
        for (const std::string& id : order.stimulusIds[t]) stimuli.push_back(byId.at(id));
        pages.push_back(videoPage(order.trialIds[t], stimuli, urls));
    }
    pages.push_back({{"type", "finish"},
                     {"name", "Thank you"},
                     {"content", "Thank you for taking part. Press the button below to send your ratings."},
                     {"showResults", false},
                     {"writeResults", true}});
    // No testId or userId: HEMVIP's main.py sets both from the URL when it serves the config.
    const ordered_json config = {{"testname", "Head-motion naturalness test"},
                                 {"stopOnErrors", true},
                                 {"showButtonPreviousPage", false},
                                 {"remoteService", "/save"},
                                 {"pages", pages}};
    return config.dump(2) + "\n";
}

namespace {

// STIM/hemvip/README.md: how the configs run in HEMVIP as it is (docs/mushra.md has the reasons).
std::string hemvipReadme(int participants, int groups, bool vimeo) {
    std::string r;
    r += "# Running this test in HEMVIP\n\n";
    r += "This folder holds " + std::to_string(participants) + " HEMVIP configs, one per participant (`NNN_gG.json`: participant NNN, test group G; "
         "the participants take the " + std::to_string(groups) + " groups in turn). Each shows its group's trials, and each trial's videos, "
         "in an order of its own; `../manifest.json` (\"presentation\") records every order. HEMVIP hands each new participant the "
         "first config by name that nobody has done, so the groups fill evenly.\n\n";
    r += "1. Get HEMVIP with its history: `git clone https://github.com/jonepatr/hemvip && cd hemvip`.\n";
    r += "2. The videos. HEMVIP's master plays every stimulus through Vimeo's player, which refuses any URL not on vimeo.com.\n";
    r += std::string("   - ") + (vimeo ? "**These configs use Vimeo URLs.** " : "") +
         "Vimeo: upload each MP4 of `../videos/` with its hidden id as the title, list `id,url` in a CSV, and run "
         "`headmotion mushra --experiment EXP --out STIM --video-urls map.csv` (nothing is rendered again).\n";
    r += std::string("   - ") + (vimeo ? "" : "**These configs use plain MP4 URLs.** ") +
         "Plain MP4s (your own web server or bucket, `--video-base-url URL`): upload `../videos/` so that `URL/<id>.mp4` serves each one, "
         "and put back the HTML5 `<video>` player from HEMVIP's own history: "
         "`git show a701d384:lib/webmushra/video/VideoVisualizer.js > lib/webmushra/video/VideoVisualizer.js`.\n";
    r += "3. The configs: `mkdir -p configs/headmotion && cp STIM/hemvip/*_g*.json configs/headmotion/` (the folder name is the test id).\n";
    r += "4. Start HEMVIP as its README says (`docker-compose -f docker-compose.yml up`, with `MONGO_USERNAME`/`MONGO_PASSWORD` set), and "
         "insert the completion code its `/save` answers with: `db.codes.insertOne({testId: \"headmotion\", code: \"https://app.prolific.com/"
         "submissions/complete?cc=XXXX\"})`.\n";
    r += "5. Participants open `http://HOST/prolific/headmotion?PROLIFIC_PID=...&STUDY_ID=...&SESSION_ID=...` in a window at least 1100 px "
         "wide.\n";
    r += "6. Export: `tools/export_data.py` stops on the date `/save` adds (\"Object of type datetime is not JSON serializable\") and leaves "
         "a truncated `output.json`. Fix it once: `sed -i 's/json.dump(output, f, indent=4)/json.dump(output, f, indent=4, default=str)/' "
         "tools/export_data.py`, set the MongoDB address and user in its `connect_to_db`, then run `python3 tools/export_data.py headmotion`.\n";
    r += "7. Analyse: `headmotion mushra-analyze --ratings output.json --manifest STIM/manifest.csv --out RESULTS`.\n\n";
    r += "HEMVIP's sliders start at 0 and its Next button never locks, so a session can be sent without watching anything: "
         "`mushra-analyze` names sessions whose ratings are all 0 (or all one value) in `screening.csv` and its report, and leaves them out.\n";
    return r;
}

}  // namespace

void writeHemvipConfigs(const std::string& stimDir, const Design& d, const VideoUrls& urls) {
    const std::vector<ParticipantOrder> orders = participantOrders(d);
    std::vector<std::string> configs, names;  // every one built (and its URLs checked) before any is written
    for (const ParticipantOrder& o : orders) configs.push_back(hemvipConfig(d, o, urls)), names.push_back(o.config);
    ensureDirectory(stimDir + "/hemvip");
    for (std::size_t i = 0; i < orders.size(); ++i)
        writeFileAtomically(stimDir + "/" + names[i], [&](std::ostream& o) { o << configs[i]; });
    const bool vimeo = !urls.empty() && urls.begin()->second.find("vimeo.com") != std::string::npos;
    writeFileAtomically(stimDir + "/hemvip/README.md", [&](std::ostream& o) { o << hemvipReadme(int(orders.size()), d.options.groups, vimeo); });
    names.push_back("README.md");
    removeHemvipConfigs(stimDir, names);
}

namespace {

// Ours: "g<digits>.json" (older versions) or "<digits>_g<digits>.json".
bool isOurConfigName(const std::string& name) {
    auto digits = [&](std::size_t from, std::size_t to) {
        return to > from && to - from <= 9 && std::all_of(name.begin() + long(from), name.begin() + long(to), [](char c) { return c >= '0' && c <= '9'; });
    };
    if (name.size() < 7 || name.substr(name.size() - 5) != ".json") return false;
    const std::size_t end = name.size() - 5;
    if (name[0] == 'g') return digits(1, end);
    const std::size_t g = name.find("_g");
    return g != std::string::npos && digits(0, g) && digits(g + 2, end);
}

}  // namespace

void removeHemvipConfigs(const std::string& stimDir, const std::vector<std::string>& keep) {
    const fs::path dir = fs::path(stimDir) / "hemvip";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    std::set<std::string> kept;
    for (const std::string& k : keep) kept.insert(fs::path(k).filename().string());
    std::vector<fs::path> stale;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if ((isOurConfigName(name) || name == "README.md") && !kept.count(name)) stale.push_back(entry.path());
    }
    for (const fs::path& p : stale) fs::remove(p, ec);
    if (fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

std::vector<Rating> parseHemvipExport(const std::string& text, const std::string& name, const Manifest& manifest) {
    return ExportReader(text, name, manifest).read();
}

}  // namespace headmotion::mushra
