// Energy-based voice activity and segments files (choices documented in vad.h).
#include "headmotion/vad.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "headmotion/error.h"
#include "headmotion/features.h"
#include "headmotion/table.h"
#include "internal.h"

namespace headmotion {

std::vector<uint8_t> voiceActivity(const Signal& mono4k, const VadConfig& config) {
    detail::requireAnalysisSignal(mono4k, "voiceActivity");
    const int frames = frameCount(mono4k.samples.size());
    std::vector<uint8_t> mask(static_cast<std::size_t>(frames), 0);
    if (frames == 0) return mask;
    // log(sum x^2) of the [-1, 1] frame -> dB re full scale of the mean square.
    const std::vector<float> logE = detail::frameLogEnergy(mono4k, 1.0, 1e-12 * kFrameLength);
    std::vector<double> level(logE.size());
    for (std::size_t t = 0; t < logE.size(); ++t)
        level[t] = 10.0 / std::log(10.0) * (double(logE[t]) - std::log(double(kFrameLength)));
    std::vector<double> sorted(level);
    auto percentile = [&](double p) {
        const std::size_t k = std::min(sorted.size() - 1, std::size_t(p * double(sorted.size() - 1) + 0.5));
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
        return sorted[k];
    };
    const double floorDb = percentile(0.10), speechDb = percentile(0.95);
    const double threshold = std::max(floorDb + config.aboveFloorDb, speechDb - config.belowSpeechDb);

    // Active frames, then hangover after each active frame.
    int sinceActive = std::numeric_limits<int>::max() / 2;
    for (int t = 0; t < frames; ++t) {
        if (level[std::size_t(t)] > threshold) sinceActive = 0;
        else ++sinceActive;
        mask[std::size_t(t)] = sinceActive <= config.hangoverFrames;
    }
    // Drop runs shorter than minSpeechFrames.
    for (int t = 0; t < frames;) {
        if (!mask[std::size_t(t)]) { ++t; continue; }
        int end = t;
        while (end < frames && mask[std::size_t(end)]) ++end;
        if (end - t < config.minSpeechFrames) std::fill(mask.begin() + t, mask.begin() + end, uint8_t(0));
        t = end;
    }
    return mask;
}

namespace {

// Comma-separated when the line has a comma (each field trimmed), else split on whitespace
// (tab-separated label files).
std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> fields;
    const bool commas = line.find(',') != std::string::npos;
    std::string cur;
    auto flush = [&](bool keepEmpty) {
        const std::size_t b = cur.find_first_not_of(" \t"), e = cur.find_last_not_of(" \t");
        std::string f = b == std::string::npos ? std::string() : cur.substr(b, e - b + 1);
        if (keepEmpty || !f.empty()) fields.push_back(f);
        cur.clear();
    };
    for (char c : line) {
        if (commas ? c == ',' : (c == ' ' || c == '\t')) flush(commas);
        else cur += c;
    }
    flush(commas);
    return fields;
}

bool parseNumber(const std::string& s, double& v) {
    if (s.empty()) return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

std::vector<uint8_t> readSegments(const std::string& path, int frames) {
    if (frames < 0) throw std::invalid_argument("readSegments: negative frame count");
    std::istringstream in(readTextFile(path, std::size_t(1) << 30, "segments"));
    std::vector<uint8_t> mask(static_cast<std::size_t>(frames), 0);
    std::string line;
    long lineNo = 0;
    bool seenContent = false;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::size_t first = line.find_first_not_of(" \t");
        if (first == std::string::npos || line[first] == '#') continue;
        const std::vector<std::string> f = splitFields(line);
        double start = 0.0, end = 0.0;
        const bool okStart = !f.empty() && parseNumber(f[0], start);
        if (!seenContent && !okStart) {  // header row
            seenContent = true;
            continue;
        }
        seenContent = true;
        if (f.size() < 2) failInput(path, atLine(lineNo), "expected 'start,end' in seconds, got '" + line + "'");
        if (!okStart) failInput(path, atField(lineNo, 1), "start '" + f[0] + "' is not a number");
        if (!parseNumber(f[1], end)) failInput(path, atField(lineNo, 2), "end '" + f[1] + "' is not a number");
        if (start < 0.0) failInput(path, atField(lineNo, 1), "start " + f[0] + " s is negative");
        if (end < start) failInput(path, atLine(lineNo), "end " + f[1] + " s is before start " + f[0] + " s");
        // Frame t (time t/100) is inside when start <= t/100 < end; the tolerance keeps decimal
        // times such as 0.07 s on their frame despite binary rounding.
        const double a = std::ceil(start * kFrameRate - 1e-6), b = std::ceil(end * kFrameRate - 1e-6);
        const long lo = long(std::clamp(a, 0.0, double(frames))), hi = long(std::clamp(b, 0.0, double(frames)));
        for (long t = lo; t < hi; ++t) mask[std::size_t(t)] = 1;
    }
    if (in.bad()) failInput(path, atLine(lineNo + 1), "read error");
    return mask;
}

double maskAgreement(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    if (a.size() != b.size()) throw std::invalid_argument("maskAgreement: masks differ in length");
    if (a.empty()) return 1.0;
    std::size_t same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) same += (a[i] != 0) == (b[i] != 0);
    return double(same) / double(a.size());
}

}  // namespace headmotion
