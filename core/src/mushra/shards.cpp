// A MUSHRA test spread over shards: the fixed assignment of stimuli to shards, the shards'
// records in STIM/shards/, and the check that they add up to the whole test.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <regex>
#include <tuple>

#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "headmotion/table.h"

namespace headmotion::mushra {

namespace fs = std::filesystem;

std::vector<std::size_t> shardStimuli(const Design& design, int shard, int shards) {
    if (shards < 1 || shard < 1 || shard > shards)
        throw UsageError("shard " + std::to_string(shard) + " of " + std::to_string(shards) + ": needs 1 <= K <= N");
    const std::vector<Stimulus>& all = design.stimuli;
    auto frames = [&](std::size_t i) { return std::lround(all[i].segment.length() / design.options.frameStep); };
    std::vector<std::size_t> order(all.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return frames(a) > frames(b); });
    std::vector<long> load(std::size_t(shards), 0);
    std::vector<std::size_t> mine;
    for (std::size_t i : order) {
        const std::size_t to = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());  // the first of the least loaded
        load[to] += frames(i);
        if (int(to) + 1 == shard) mine.push_back(i);
    }
    std::sort(mine.begin(), mine.end());
    return mine;
}

std::string designFingerprint(const Design& design, const VideoUrls& urls) {
    Design d = design;
    d.rendering.clear();
    std::string text = manifestText(d) + manifestJson(d);
    for (const auto& [id, url] : urls) text += id + " " + url + "\n";
    return sha256(text);
}

std::string shardRecordPath(const std::string& stimDir, int shard, int shards) {
    return stimDir + "/shards/" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".json";
}

void writeShardRecord(const std::string& stimDir, const ShardRecord& r) {
    nlohmann::ordered_json rendering = nlohmann::ordered_json::object();
    for (const auto& [key, value] : r.rendering) rendering[key] = value;
    const nlohmann::ordered_json j = {{"format", "headmotion mushra shard record"},
                                      {"shard", r.shard},
                                      {"shards", r.shards},
                                      {"design", r.design},
                                      {"done", r.done},
                                      {"rendering", rendering},
                                      {"stimuli", r.stimuli}};
    ensureDirectory(stimDir + "/shards");
    writeFileAtomically(shardRecordPath(stimDir, r.shard, r.shards), [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

std::vector<ShardRecord> readShardRecords(const std::string& stimDir) {
    std::vector<ShardRecord> records;
    const fs::path dir = fs::path(stimDir) / "shards";
    if (!fs::is_directory(dir)) return records;
    static const std::regex name(R"(([0-9]{1,6})-of-([0-9]{1,6})\.json)");
    for (const auto& e : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (!std::regex_match(file, m, name)) continue;
        ShardRecord r;
        r.path = e.path().string();
        try {
            const nlohmann::json j = nlohmann::json::parse(readTextFile(r.path));
            r.shard = j.at("shard").get<int>();
            r.shards = j.at("shards").get<int>();
            r.design = j.at("design").get<std::string>();
            r.done = j.at("done").get<bool>();
            for (const auto& [key, value] : j.at("rendering").items()) r.rendering.emplace_back(key, value.get<std::string>());
            r.stimuli = j.at("stimuli").get<std::vector<std::string>>();
        } catch (const nlohmann::json::exception& ex) {
            failInput(r.path, "", std::string("not a shard record: ") + ex.what());
        }
        if (std::to_string(r.shard) != m[1].str() || std::to_string(r.shards) != m[2].str())
            failInput(r.path, "", "records shard " + std::to_string(r.shard) + " of " + std::to_string(r.shards) + ", not what its name says");
        records.push_back(std::move(r));
    }
    std::sort(records.begin(), records.end(),
              [](const ShardRecord& a, const ShardRecord& b) { return std::tie(a.shards, a.shard) < std::tie(b.shards, b.shard); });
    return records;
}

ShardStatus shardStatus(const std::string& stimDir, const Design& design, const std::string& fingerprint) {
    const std::vector<ShardRecord> records = readShardRecords(stimDir);
    ShardStatus s;
    for (const ShardRecord& r : records) {
        if (r.shards != records.front().shards)
            failInput(r.path, "", "a shard of " + std::to_string(r.shards) + " beside " + records.front().path + ", a shard of " +
                                      std::to_string(records.front().shards) + ": one test is split one way (remove the other way's records)");
        if (r.design != fingerprint)
            failInput(r.path, "", "recorded for another design (other options or experiment than this run's); remove it or run with the same options");
    }
    if (records.empty()) return s;
    s.shards = records.front().shards;
    std::vector<const ShardRecord*> done(std::size_t(s.shards) + 1, nullptr);
    for (const ShardRecord& r : records)
        if (r.done) done[std::size_t(r.shard)] = &r;
    for (int k = 1; k <= s.shards; ++k)
        if (!done[std::size_t(k)]) s.unfinished.push_back(k);
    for (const Stimulus& st : design.stimuli)
        if (!fs::exists(fs::path(stimDir) / st.file)) s.missingVideos.push_back(st.file);
    std::vector<std::pair<std::string, std::vector<std::string>>> values;  // key -> distinct values, in shard order
    for (int k = 1; k <= s.shards; ++k) {
        if (!done[std::size_t(k)]) continue;
        for (const auto& entry : done[std::size_t(k)]->rendering) {
            const std::string& key = entry.first;
            const std::string& value = entry.second;
            auto at = std::find_if(values.begin(), values.end(), [&](const auto& kv) { return kv.first == key; });
            if (at == values.end()) at = values.insert(values.end(), {key, {}});
            if (std::find(at->second.begin(), at->second.end(), value) == at->second.end()) at->second.push_back(value);
        }
    }
    for (const auto& [key, distinct] : values) {
        std::string joined;
        for (const std::string& v : distinct) joined += (joined.empty() ? "" : " | ") + v;
        s.rendering.emplace_back(key, joined);
    }
    return s;
}

}  // namespace headmotion::mushra
