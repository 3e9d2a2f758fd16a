// MUSHRA: statistics against scipy, ratings validation, the design's determinism, the rendered
// stimuli (ffprobe), and the test page in headless chromium (tests/mushra/page_test.mjs).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "headmotion/audio.h"
#include "headmotion/error.h"
#include "headmotion/mushra.h"
#include "headmotion/table.h"
#include "test_support.h"

using namespace headmotion;
using namespace headmotion::test;
namespace fs = std::filesystem;

namespace {

// A tiny experiment-like folder: a 40 s take (tone bursts and pauses), ground truth for
// train 0-20 s, valid 20-26 s, test 26-40 s, three systems' predictions.
void makeExperiment(const std::string& dir) {
    fs::create_directories(dir + "/models");
    Signal s;
    s.rate = 16000;
    s.samples.resize(std::size_t(s.rate) * 40);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> noise(-0.05f, 0.05f);
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
        const double t = double(i) / s.rate;
        const bool on = std::sin(2 * M_PI * 0.4 * t) > -0.3;
        s.samples[i] = on ? float(0.3 * std::sin(2 * M_PI * 170 * t)) + noise(rng) : 0.0f;
    }
    writeWav(dir + "/take.wav", s);
    FakeExperiment spec;
    spec.audio = {dir + "/take.wav"};
    spec.pieces = {{kTrain, 0, 0, 2000}, {kValid, 0, 2000, 600}, {kTest, 0, 2600, 1400}};
    spec.alpha = 0.5;
    writeFakeExperiment(dir, spec);
    writeFile(dir + "/models/cccae.hmm", "cccae model bytes");
    writeFile(dir + "/models/regression_cccae.hmm", "regression bytes");
}

bool haveScipy() { return run("/usr/bin/python3 -c 'import scipy.stats' 2>/dev/null").exitCode == 0; }

std::string pyList(const std::vector<double>& v) {
    std::ostringstream o;
    o.precision(17);
    o << "[";
    for (std::size_t i = 0; i < v.size(); ++i) o << (i ? "," : "") << v[i];
    return o.str() + "]";
}

}  // namespace

// ---- statistics against scipy 1.10 ----------------------------------------------------------

TEST(MushraStats, WilcoxonHolmAndIntervalsMatchScipy) {
    if (!haveScipy()) GTEST_SKIP() << "/usr/bin/python3 has no scipy (apt-get install python3-scipy)";
    std::mt19937 rng(11);
    // Cases that take every branch: exact without ties, exact with tied ranks (half-integer R+),
    // zeros (normal approximation at small n), n > 50, a lopsided one, one with a centre R+.
    std::vector<std::vector<double>> cases;
    auto ints = [&](int n, int lo, int hi, int shift) {
        std::vector<double> d;
        std::uniform_int_distribution<int> u(lo, hi);
        for (int i = 0; i < n; ++i) {
            int v = u(rng) + shift;
            d.push_back(v);
        }
        return d;
    };
    std::vector<double> distinct;
    for (int i = 1; i <= 12; ++i) distinct.push_back((i % 3 == 0 ? -1.0 : 1.0) * (i + 0.25 * i * i));
    cases.push_back(distinct);
    std::vector<double> tied = ints(15, -30, 30, 5);
    tied.erase(std::remove(tied.begin(), tied.end(), 0.0), tied.end());
    tied.push_back(7), tied.push_back(-7), tied.push_back(7);
    cases.push_back(tied);
    std::vector<double> withZeros = ints(20, -10, 10, 2);
    withZeros.push_back(0);
    cases.push_back(withZeros);
    cases.push_back(ints(80, -40, 60, 8));
    cases.push_back(ints(9, 5, 40, 0));
    cases.push_back({1, -1, 2, -2, 3, -3});

    std::vector<double> ps;
    std::ostringstream py;
    py << "import numpy as np, scipy, scipy.stats as st\nassert scipy.__version__.startswith('1.10'), scipy.__version__\n"
          "import warnings\nwarnings.simplefilter('ignore')\ncases=[";
    for (const auto& c : cases) py << pyList(c) << ",";
    py << "]\nps=[]\nfor d in cases:\n    r=st.wilcoxon(d)\n    ps.append(r.pvalue)\n    print('%.17g %.17g' % (r.statistic, r.pvalue))\n"
          "m=len(ps); o=np.argsort(ps, kind='stable'); adj=[0]*m; run=0\n"
          "for j,i in enumerate(o):\n    run=max(run, min(1,(m-j)*ps[i])); adj[i]=run\n"
          "print(' '.join('%.17g' % a for a in adj))\n"
          "for d in cases:\n    x=np.sort(np.array(d)); n=len(x)\n"
          "    h=st.t.ppf(0.975,n-1)*np.std(x,ddof=1)/np.sqrt(n)\n"
          "    k=max([j for j in range(0,n+1) if st.binom.cdf(j-1,n,0.5)<=0.025])\n"
          "    lo,hi=(x[k-1],x[n-k]) if k>=1 else (x[0],x[-1])\n"
          "    print('%.17g %.17g %.17g %.17g %.17g' % (np.median(x), np.mean(x)-h, np.mean(x)+h, lo, hi))\n";
    TempDir dir;
    writeFile(dir.file("ref.py"), py.str());
    const CommandResult r = run("/usr/bin/python3 " + shellQuote(dir.file("ref.py")));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::istringstream in(r.out);
    for (std::size_t c = 0; c < cases.size(); ++c) {
        double stat = 0, p = 0;
        in >> stat >> p;
        const mushra::WilcoxonResult w = mushra::wilcoxonSignedRank(cases[c]);
        EXPECT_NEAR(w.statistic, stat, 1e-6) << "case " << c;
        EXPECT_NEAR(w.p, p, 1e-6) << "case " << c << (w.exact ? " exact" : " normal");
        ps.push_back(w.p);
    }
    const std::vector<double> adjusted = mushra::holm(ps);
    for (std::size_t c = 0; c < cases.size(); ++c) {
        double a = 0;
        in >> a;
        EXPECT_NEAR(adjusted[c], a, 1e-6) << "Holm, case " << c;
    }
    for (std::size_t c = 0; c < cases.size(); ++c) {
        double median = 0, lo = 0, hi = 0, mlo = 0, mhi = 0;
        in >> median >> lo >> hi >> mlo >> mhi;
        const mushra::ConditionSummary s = mushra::summarise("x", cases[c]);
        EXPECT_NEAR(s.median, median, 1e-6) << "case " << c;
        EXPECT_NEAR(s.meanCi.low, lo, 1e-6) << "case " << c;
        EXPECT_NEAR(s.meanCi.high, hi, 1e-6) << "case " << c;
        EXPECT_NEAR(s.medianCi.low, mlo, 1e-9) << "case " << c;
        EXPECT_NEAR(s.medianCi.high, mhi, 1e-9) << "case " << c;
    }
    EXPECT_TRUE(in.good());
    // The exact branch was taken where scipy takes it.
    EXPECT_TRUE(mushra::wilcoxonSignedRank(cases[1]).exact);
    EXPECT_FALSE(mushra::wilcoxonSignedRank(cases[2]).exact);
    EXPECT_FALSE(mushra::wilcoxonSignedRank(cases[3]).exact);
    // All pairs equal: p = 1 (scipy raises; the report must still be written).
    EXPECT_EQ(mushra::wilcoxonSignedRank({0, 0, 0}).p, 1.0);
}

// ---- design ----------------------------------------------------------------------------------

TEST(MushraDesign, SameSeedSameManifestAndThePapersDesign) {
    TempDir dir;
    makeExperiment(dir.file("exp"));
    mushra::DesignOptions o;
    o.groups = 3;
    o.samples = 2;
    o.seed = 42;
    const mushra::Design a = mushra::planDesign(dir.file("exp"), o);
    const mushra::Design b = mushra::planDesign(dir.file("exp"), o);
    EXPECT_EQ(mushra::manifestText(a), mushra::manifestText(b));
    o.seed = 43;
    EXPECT_NE(mushra::manifestText(a), mushra::manifestText(mushra::planDesign(dir.file("exp"), o)));

    // 6 segments of 8-12 s cannot fit apart in a 14 s test split: said, in the manifest too.
    ASSERT_EQ(a.warnings.size(), 1u);
    EXPECT_NE(mushra::manifestText(a).find("# warning: the test split holds 14.0 s"), std::string::npos);
    mushra::DesignOptions one;
    one.groups = one.samples = 1;
    EXPECT_TRUE(mushra::planDesign(dir.file("exp"), one).warnings.empty());
    ASSERT_EQ(a.stimuli.size(), 3u * 2u * 5u);
    EXPECT_EQ(a.conditions, (std::vector<std::string>{"reference", "ae", "cccae", "mfcc", "anchor"}));
    std::set<std::string> ids;
    const std::regex idPattern("s[0-9a-f]{10}");
    for (const mushra::Stimulus& s : a.stimuli) {
        EXPECT_TRUE(std::regex_match(s.id, idPattern)) << s.id;
        EXPECT_TRUE(ids.insert(s.id).second) << "duplicate id " << s.id;
        EXPECT_EQ(s.file, "videos/" + s.id + ".mp4");
        EXPECT_GE(s.segment.length(), 8.0 - 1e-9);
        EXPECT_LE(s.segment.length(), 12.0 + 1e-9);
        EXPECT_NEAR(std::remainder(s.segment.start, 0.04), 0.0, 1e-9) << "starts on a video frame";
        EXPECT_GE(s.segment.start, 26.0 - 1e-9) << "segments come from the test split";
        EXPECT_LE(s.segment.end, 40.0 + 1e-9);
        EXPECT_NEAR(s.source.length(), s.segment.length(), 1e-9);
        if (s.condition == "anchor") {
            EXPECT_EQ(s.source.take, s.segment.take);
            EXPECT_TRUE(s.source.end <= s.segment.start + 1e-9 || s.source.start >= s.segment.end - 1e-9)
                << "the shifted anchor must not overlap its segment";
        } else {
            EXPECT_EQ(s.source.start, s.segment.start);
        }
        if (s.condition == "cccae") {
            EXPECT_EQ(s.alpha, 0.5);
            EXPECT_EQ(s.modelHash, mushra::sha256("cccae model bytes") + " " + mushra::sha256("regression bytes"));
        }
    }
    // Every condition of a trial plays the same stretch of audio.
    for (std::size_t i = 0; i < a.stimuli.size(); i += 5)
        for (std::size_t k = 1; k < 5; ++k) {
            EXPECT_EQ(a.stimuli[i + k].trialId, a.stimuli[i].trialId);
            EXPECT_EQ(a.stimuli[i + k].segment.start, a.stimuli[i].segment.start);
        }
    // The page holds every stimulus, by relative path.
    const std::string html = mushra::testPageHtml(a);
    for (const mushra::Stimulus& s : a.stimuli) EXPECT_NE(html.find("\"" + s.file + "\""), std::string::npos);
    EXPECT_EQ(html.find("reference"), std::string::npos) << "the page must not name conditions";
}

TEST(MushraDesign, KnownSha256AndClearErrors) {
    EXPECT_EQ(mushra::sha256("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(mushra::sha256(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    TempDir dir;
    makeExperiment(dir.file("exp"));
    mushra::DesignOptions o;
    o.anchor = "other-take";
    try {
        mushra::planDesign(dir.file("exp"), o);
        FAIL() << "one test take cannot give an other-take anchor";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("at least two test takes"), std::string::npos) << e.what();
    }
    o.anchor = "shifted";
    o.minSeconds = 15;
    o.maxSeconds = 16;
    try {
        mushra::planDesign(dir.file("exp"), o);
        FAIL() << "a 14 s test split has no 15 s segment";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("groundtruth_test.csv"), std::string::npos) << e.what();
    }
}

TEST(MushraDesign, AFolderWithoutItsRecordOfTakesIsAOneLineErrorNamingConfigJson) {
    TempDir dir;
    const std::string exp = dir.file("exp");
    makeExperiment(exp);
    writeFile(exp + "/config.json", "{\"cccae\": {\"alpha\": 1.0}}");  // as folders before the record
    const std::string e = inputErrorOf([&] { mushra::readExperiment(exp); });
    EXPECT_NE(e.find(exp + "/config.json:key data: missing"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    // An override of a take's audio wins over the recorded one.
    makeExperiment(exp);
    EXPECT_EQ(mushra::readExperiment(exp, {{0, "/x/given.wav"}}).audio.at(0), "/x/given.wav");
    EXPECT_EQ(mushra::readExperiment(exp).audio.at(0), exp + "/take.wav");
}

// ---- ratings validation ---------------------------------------------------------------------

class MushraRatings : public ::testing::Test {
protected:
    void SetUp() override {
        makeExperiment(dir.file("exp"));
        mushra::DesignOptions o;
        o.groups = 1;
        o.samples = 2;
        design = mushra::planDesign(dir.file("exp"), o);
        mushra::writeManifest(dir.file("manifest.csv"), design);
    }
    std::string goodCsv(const std::string& participant, double referenceScore = 95) {
        std::string csv = "session_test_id,trial_id,rating_stimulus,rating_score,rating_time,rating_comment\n";
        for (const mushra::Stimulus& s : design.stimuli)
            csv += participant + "," + s.trialId + "," + s.id + "," +
                   std::to_string(s.condition == "reference" ? referenceScore : s.condition == "anchor" ? 10 : 50) + ",1200,\"ok, fine\"\n";
        return csv;
    }
    CommandResult analyze(const std::vector<std::string>& files) {
        std::string args = "mushra-analyze --manifest " + shellQuote(dir.file("manifest.csv")) + " --out " + shellQuote(dir.file("out"));
        for (const std::string& f : files) args += " --ratings " + shellQuote(f);
        return runCli(args);
    }
    void expectRejected(const std::string& csv, const std::string& place, const std::string& what) {
        writeFile(dir.file("bad.csv"), csv);
        const CommandResult r = analyze({dir.file("bad.csv")});
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_NE(r.err.find(dir.file("bad.csv") + ":" + place), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        EXPECT_FALSE(fs::exists(dir.file("out"))) << "nothing may be written";
    }
    TempDir dir;
    mushra::Design design;
};

TEST_F(MushraRatings, BadInputIsOneLineNamingFileAndLineAndWritesNothing) {
    const std::string good = goodCsv("p1");
    std::string missing = good;
    missing.replace(missing.find(",rating_time"), 12, ",time_spent");
    expectRejected(missing, "line 1", "missing column 'rating_time'");

    auto withLine = [&](int line, const std::string& replacement) {
        std::istringstream in(good);
        std::string l, out;
        for (int k = 1; std::getline(in, l); ++k) out += (k == line ? replacement : l) + "\n";
        return out;
    };
    const mushra::Stimulus& s0 = design.stimuli[0];
    expectRejected(withLine(3, "p1," + design.stimuli[1].trialId + "," + design.stimuli[1].id + ",120,5,"), "line 3, field 4", "outside 0-100");
    expectRejected(withLine(3, "p1," + design.stimuli[1].trialId + "," + design.stimuli[1].id + ",-1,5,"), "line 3, field 4", "outside 0-100");
    expectRejected(withLine(4, "p1," + design.stimuli[2].trialId + "," + design.stimuli[2].id + ",abc,5,"), "line 4, field 4", "not a number");
    expectRejected(withLine(5, "p1," + s0.trialId + ",s0000000000,50,5,"), "line 5, field 3", "unknown stimulus 's0000000000'");
    expectRejected(withLine(6, "p1," + s0.trialId + "," + s0.id + ",50,5,"), "line 6", "duplicate");
    expectRejected(withLine(2, "p1,g9t9," + s0.id + ",50,5,"), "line 2, field 2", "belongs to trial");

    // A duplicate across two files names the second file and the first place.
    writeFile(dir.file("a.csv"), good);
    writeFile(dir.file("b.csv"), good);
    const CommandResult r = analyze({dir.file("a.csv"), dir.file("b.csv")});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(dir.file("b.csv") + ":line 2: duplicate"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(dir.file("a.csv") + " line 2"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("out")));
}

TEST_F(MushraRatings, PostScreeningExcludesWhoRatesTheReferenceBelow90) {
    writeFile(dir.file("p1.csv"), goodCsv("p1", 95));
    writeFile(dir.file("p2.csv"), goodCsv("p2", 70));  // reference < 90 in 2 of 2 trials
    const CommandResult r = analyze({dir.file("p1.csv"), dir.file("p2.csv")});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("excluded p2"), std::string::npos) << r.out;
    const std::string report = readFile(dir.file("out/report.md"));
    EXPECT_NE(report.find("Excluded: p2."), std::string::npos) << report;
    const std::string screening = readFile(dir.file("out/screening.csv"));
    EXPECT_NE(screening.find("p1,2,0,0"), std::string::npos) << screening;
    EXPECT_NE(screening.find("p2,2,2,1"), std::string::npos) << screening;
    // Only p1's ratings count: the reference's median is 95, not 82.5.
    EXPECT_NE(readFile(dir.file("out/summary.csv")).find("reference,2,95,"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir.file("out/boxplot.png")));
    const std::string wilcoxon = readFile(dir.file("out/wilcoxon.csv"));
    EXPECT_EQ(std::count(wilcoxon.begin(), wilcoxon.end(), '\n'), 1 + 10) << "header + C(5, 2) pairs";
}

// ---- rendered stimuli -------------------------------------------------------------------------

TEST(MushraStimuli, DurationsStreamsAndIdenticalAudio) {
    if (run("ffprobe -version >/dev/null 2>&1").exitCode != 0) GTEST_SKIP() << "ffprobe is missing (apt-get install ffmpeg)";
    if (runCli("mushra --help").exitCode != 0) GTEST_SKIP() << "headmotion was built without rendering";
    TempDir dir;
    makeExperiment(dir.file("exp"));
    const std::string cmd = "mushra --experiment " + shellQuote(dir.file("exp")) + " --groups 1 --samples 1 --size 320x180 --lod 0.15 --msaa 0 --out " + shellQuote(dir.file("stim"));
    const CommandResult r = runCli(cmd);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const mushra::Manifest m = mushra::readManifest(dir.file("stim/manifest.csv"));
    ASSERT_EQ(m.entries.size(), 5u);
    std::set<std::string> audioHashes;
    for (const mushra::ManifestEntry& e : m.entries) {
        const std::string video = dir.file("stim/" + e.file);
        ASSERT_TRUE(fs::exists(video)) << video;
        const CommandResult probe = run("ffprobe -v error -show_entries format=duration:stream=codec_type -of default=nw=1 " + shellQuote(video));
        ASSERT_EQ(probe.exitCode, 0) << probe.err;
        EXPECT_NE(probe.out.find("codec_type=video"), std::string::npos) << probe.out;
        EXPECT_NE(probe.out.find("codec_type=audio"), std::string::npos) << probe.out;
        const std::size_t at = probe.out.find("duration=");
        ASSERT_NE(at, std::string::npos);
        const double duration = std::stod(probe.out.substr(at + 9));
        EXPECT_GE(duration, 8.0) << e.condition;
        EXPECT_LE(duration, 12.0 + 0.1) << e.condition;
        const CommandResult pcm = run("ffmpeg -v error -i " + shellQuote(video) + " -map 0:a -f s16le - | sha256sum");
        ASSERT_EQ(pcm.exitCode, 0) << pcm.err;
        audioHashes.insert(pcm.out.substr(0, 64));
    }
    EXPECT_EQ(audioHashes.size(), 1u) << "every condition of a segment must have the same decoded audio";
    EXPECT_TRUE(fs::exists(dir.file("stim/index.html")));
    EXPECT_TRUE(fs::exists(dir.file("stim/hemvip.json")));

    // A re-run renders only what is missing.
    const std::string first = dir.file("stim/" + m.entries[0].file);
    const auto stamp = fs::last_write_time(first);
    fs::remove(dir.file("stim/" + m.entries[1].file));
    const CommandResult again = runCli(cmd);
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_NE(again.out.find("4 already rendered, 1 to render"), std::string::npos) << again.out;
    EXPECT_EQ(fs::last_write_time(first), stamp);
    EXPECT_TRUE(fs::exists(dir.file("stim/" + m.entries[1].file)));
}

// ---- the page in headless chromium ------------------------------------------------------------

TEST(MushraPage, DrivenInHeadlessChromium) {
    const std::string script = std::string(HEADMOTION_SOURCE_DIR) + "/tests/mushra/page_test.mjs";
    if (run("command -v node >/dev/null 2>&1").exitCode != 0) GTEST_SKIP() << "node is missing (apt-get install nodejs npm)";
    const CommandResult r = run("node " + shellQuote(script) + " --cli " + shellQuote(HEADMOTION_CLI));
    if (r.exitCode == 77) GTEST_SKIP() << r.out;
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("all checks passed"), std::string::npos) << r.out;
}
