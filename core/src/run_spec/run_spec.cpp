// What a run is asked to do: the split roles, the take and split texts, the fold rule (run_spec.h).
#include "headmotion/run_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "headmotion/error.h"

namespace headmotion {

// ---- the split roles ----------------------------------------------------------------------------

namespace {
const char* const kSplitNames[kSplitCount] = {"train", "valid", "test"};
}

const char* splitName(int split) { return split >= 0 && split < kSplitCount ? kSplitNames[split] : "?"; }

int splitIndex(const std::string& name) {
    for (int s = 0; s < kSplitCount; ++s)
        if (name == kSplitNames[s]) return s;
    throw UsageError("split '" + name + "': expected train, valid or test");
}

// ---- parsing ------------------------------------------------------------------------------------

TakeSpec parseTake(const std::string& text) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t colon = text.find(':', start);
        parts.push_back(text.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty())
        throw UsageError("--take " + text + ": expected AUDIO:MOTION or AUDIO:MOTION:SEGMENTS (e.g. a.wav:a.bvh)");
    return {parts[0], parts[1], parts.size() == 3 ? parts[2] : ""};
}

namespace {

std::vector<std::string> splitOn(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

// "kfold:K" (the text starts with "kfold:"): K a whole number in 2..1000, else UsageError.
SplitSpec parseKfoldSplit(const std::string& text) {
    SplitSpec s;
    s.text = text;
    s.kind = SplitSpec::Kind::Kfold;
    const std::string k = text.substr(6);
    std::size_t used = 0;
    long v = 0;
    try {
        v = std::stol(k, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (k.empty() || used != k.size() || !std::isdigit(static_cast<unsigned char>(k[0])))
        throw UsageError("--split " + text + ": '" + k + "' is not a whole number of folds (e.g. kfold:6)");
    if (v < 2 || v > 1000) throw UsageError("--split " + text + ": the number of folds must be in 2..1000");
    s.folds = int(v);
    return s;
}

double parseFraction(const std::string& s, const std::string& whole) {
    try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used == s.size() && v >= 0 && v <= 1) return v;
    } catch (const std::exception&) {
    }
    throw UsageError("--split " + whole + ": '" + s + "' is not a fraction in [0, 1]");
}

}  // namespace

SplitSpec parseSplit(const std::string& text) {
    SplitSpec s;
    s.text = text;
    if (text.rfind("time:", 0) == 0) {
        s.kind = SplitSpec::Kind::Time;
        const auto f = splitOn(text.substr(5), ',');
        if (f.size() != 3) throw UsageError("--split " + text + ": expected time:TRAIN,VALID,TEST fractions, e.g. time:0.7,0.15,0.15");
        s.trainFraction = parseFraction(f[0], text);
        s.validFraction = parseFraction(f[1], text);
        s.testFraction = parseFraction(f[2], text);
        if (std::abs(s.trainFraction + s.validFraction + s.testFraction - 1.0) > 1e-6)
            throw UsageError("--split " + text + ": the fractions must add up to 1");
        if (s.trainFraction <= 0 || s.testFraction <= 0) throw UsageError("--split " + text + ": train and test must not be empty");
        return s;
    }
    if (text.rfind("takes:", 0) == 0) {
        s.kind = SplitSpec::Kind::Takes;
        const auto groups = splitOn(text.substr(6), '/');
        if (groups.size() != 3) throw UsageError("--split " + text + ": expected takes:TRAIN/VALID/TEST, e.g. takes:0,1/2/3");
        std::vector<int>* lists[3] = {&s.train, &s.valid, &s.test};
        for (int g = 0; g < 3; ++g) {
            if (groups[std::size_t(g)].empty()) continue;
            for (const auto& item : splitOn(groups[std::size_t(g)], ',')) {
                try {
                    std::size_t used = 0;
                    const long v = std::stol(item, &used);
                    if (used != item.size() || v < 0 || v > 100000) throw std::invalid_argument(item);
                    lists[g]->push_back(int(v));
                } catch (const std::exception&) {
                    throw UsageError("--split " + text + ": '" + item + "' is not a take index");
                }
            }
        }
        if (s.train.empty() || s.test.empty()) throw UsageError("--split " + text + ": train and test need at least one take each");
        return s;
    }
    if (text.rfind("kfold:", 0) == 0) return parseKfoldSplit(text);
    throw UsageError("--split " + text + ": expected takes:TRAIN/VALID/TEST, time:TRAIN,VALID,TEST or kfold:K");
}

void validateSplit(const SplitSpec& split, int takes) {
    if (split.kind != SplitSpec::Kind::Takes) return;
    std::vector<int> seen(std::size_t(std::max(0, takes)), 0);
    for (const auto* list : {&split.train, &split.valid, &split.test})
        for (int i : *list) {
            if (i >= takes)
                throw UsageError("--split " + split.text + ": take " + std::to_string(i) + " does not exist (" + std::to_string(takes) +
                                 " --take given, indices from 0)");
            if (seen[std::size_t(i)]++) throw UsageError("--split " + split.text + ": take " + std::to_string(i) + " is in two splits");
        }
}

// ---- the fold rule ------------------------------------------------------------------------------

std::vector<FoldCut> foldCuts(int folds, int fold, int take, int takes, Eigen::Index n, Eigen::Index minTestFrames,
                              const std::string& name) {
    const std::string split = "kfold:" + std::to_string(folds);
    if (folds < 2) throw UsageError("--split " + split + ": the number of folds must be at least 2");
    if (fold < 1 || fold > folds) throw UsageError("--split " + split + ": fold " + std::to_string(fold) + " is not in 1.." + std::to_string(folds));
    // The test stretch [a, b) of this take in this fold (empty: the whole take trains).
    Eigen::Index a = 0, b = 0;
    if (takes >= folds) {
        if (take % folds == fold - 1) a = 0, b = n;
        if (n < minTestFrames)
            failInput(name, "", split + " tests this take (take " + std::to_string(take) + ", " + std::to_string(n) +
                                    " frames) whole, and it is shorter than two local-CCA windows (" + std::to_string(minTestFrames) +
                                    " frames) that its chance distribution needs: use longer takes, or fewer folds than takes to cut them in time");
    } else {
        a = Eigen::Index(std::llround(double(n) * double(fold - 1) / double(folds)));
        b = Eigen::Index(std::llround(double(n) * double(fold) / double(folds)));
        // The shortest fold decides; rounding makes folds differ by at most a frame.
        const Eigen::Index shortest = n / folds;
        if (shortest < minTestFrames) {
            const long most = long(n / std::max<Eigen::Index>(1, minTestFrames));
            failInput(name, "", split + " cuts take " + std::to_string(take) + " (" + std::to_string(n) + " frames) into folds of " +
                                    std::to_string(shortest) + " frames, fewer than two local-CCA windows (" + std::to_string(minTestFrames) +
                                    " frames) that each fold's chance distribution needs: " +
                                    (most >= 2 ? "at most kfold:" + std::to_string(most) + " here" : "the take is too short for cross-validation"));
        }
    }
    std::vector<FoldCut> out;
    const auto add = [&](int s, Eigen::Index from, Eigen::Index to) {
        if (to > from) out.push_back({s, from, to});
    };
    if (b <= a) {  // a training take: its last 15 % validates
        const Eigen::Index v = Eigen::Index(std::llround(double(n) * kKfoldValidFraction));
        add(kTrain, 0, n - v);
        add(kValid, n - v, n);
        return out;
    }
    const Eigen::Index before = a, after = n - b;
    const Eigen::Index v = Eigen::Index(std::llround(double(before + after) * kKfoldValidFraction));
    if (after > v) {  // validation at the end of the take, apart from the test stretch
        add(kTrain, 0, a);
        add(kTest, a, b);
        add(kTrain, b, n - v);
        add(kValid, n - v, n);
    } else {  // the test stretch reaches (near) the end: validation at the start
        add(kValid, 0, v);
        add(kTrain, v, a);
        add(kTest, a, b);
        add(kTrain, b, n);
    }
    return out;
}

}  // namespace headmotion
