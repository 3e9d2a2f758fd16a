// Plotting: the PDF, SVG and PNG are one drawing (pdfinfo reads the PDF, the SVG parses as XML,
// the PNG decodes to the rasteriser's pixels), bars land at their values, every figure of a
// report keeps its text inside and apart and its legends off the data, the paper's names label
// the systems, and bad input fails naming the chart while earlier files survive.
// HEADMOTION_PLOT_DIR keeps the figures for a person to look at.
#include "headmotion/error.h"
#include "headmotion/plot.h"
#include "headmotion/report.h"
#include "headmotion/systems.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

using namespace headmotion;
using headmotion::test::TempDir;
using headmotion::test::readFile;
using headmotion::test::writeFile;

namespace {

RgbImage decodePng(const std::string& path) {
    const std::string bytes = readFile(path);
    RgbImage d;
    int comp = 0;
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &d.width, &d.height, &comp, 3);
    if (!px) return d;
    d.rgb.assign(px, px + static_cast<size_t>(d.width) * d.height * 3);
    stbi_image_free(px);
    return d;
}

std::string run(const std::string& command) {
    std::string out;
    if (FILE* p = popen((command + " 2>&1").c_str(), "r")) {
        char buf[512];
        while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        if (pclose(p) != 0) out += "\n(exit non-zero)";
    }
    return out;
}

// Where to leave figures for a person to inspect; a temp folder otherwise.
std::string figureDir(const TempDir& tmp) {
    const char* keep = std::getenv("HEADMOTION_PLOT_DIR");
    if (keep && *keep) {
        std::filesystem::create_directories(keep);
        return keep;
    }
    return tmp.path();
}

BarChart sdChart() {
    BarChart c;
    c.title = "SD of head rotation";
    c.yLabel = "SD (rad)";
    c.groups = {"rx", "ry", "rz"};
    c.series = {"Ground truth", "M_MFCC", "M_AE", "M_CCCAE", "M_CCCAE + post-filter"};
    c.values = {{0.10, 0.20, 0.05}, {0.04, 0.08, 0.02}, {0.06, 0.11, 0.03}, {0.09, 0.17, 0.045}, {0.085, 0.16, 0.04}};
    c.yMin = 0;
    c.yMax = 0.25;
    return c;
}

// The layout properties every figure must have.
void expectCleanLayout(const Figure& f, const std::string& name) {
    SCOPED_TRACE(name);
    const Box canvas{0, 0, f.width(), f.height()};
    const auto& texts = f.texts();
    ASSERT_FALSE(texts.empty());
    for (size_t i = 0; i < texts.size(); ++i) {
        EXPECT_TRUE(canvas.contains(texts[i].box)) << "'" << texts[i].text << "' leaves the canvas";
        EXPECT_EQ(texts[i].text.find("\xE2\x80\xA6"), std::string::npos) << "'" << texts[i].text << "' was shortened";
        for (size_t j = i + 1; j < texts.size(); ++j)
            EXPECT_FALSE(texts[i].box.overlaps(texts[j].box)) << "'" << texts[i].text << "' overlaps '" << texts[j].text << "'";
    }
    for (const Box& legend : f.legends)
        for (const auto& series : f.dataPoints)
            for (const Point& p : series) EXPECT_FALSE(legend.contains(p)) << "a legend covers a data point";
}

// A report's results with every system, the chance, a long test split and the lag analysis.
ExperimentResults sampleResults(std::size_t windows) {
    ExperimentResults r;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.2, 0.9);
    std::vector<std::string> systems = {"groundtruth"};
    for (const SystemInfo& s : systemRegistry()) systems.push_back(s.id);
    for (const std::string& s : systems)
        for (int axis = 0; axis < 3; ++axis) r.sd.push_back({s, axis, 0.01 * u(rng), u(rng)});
    for (const SystemInfo& s : systemRegistry()) {
        Table2Row t;
        t.system = s.id, t.split = "test", t.localCca = u(rng), t.low = t.localCca - 0.05, t.high = t.localCca + 0.05;
        r.table2.push_back(t);
        LocalCcaCurve c;
        c.system = s.id;
        for (std::size_t w = 0; w < windows; ++w) c.seconds.push_back(1.5 + 3.0 * w), c.scores.push_back(u(rng));
        r.curves.push_back(c);
    }
    r.chance.push_back({"test", 0.16, 0.31, {1, 2}, {0.1, 0.2}});
    for (const std::string f : {"f0e", "fbank", "mfcc", "waveform", "w_ae", "w_cccae"})
        r.table1.push_back({f, "test", u(rng), 0.1, 0.6, 0.1, u(rng) - 0.1, 10, 0});
    for (const std::string f : {"energy", "f0", "mfcc"})
        for (const std::string axis : {"rx", "ry", "rz"}) {
            LagCurve c;
            c.feature = f, c.axis = axis;
            for (int k = -100; k <= 100; ++k) c.lagFrames.push_back(k), c.r.push_back(0.3 * std::sin(k / 20.0) * u(rng));
            c.chanceLow = -0.1, c.chanceHigh = 0.1 + 0.01 * axis.back();
            r.lag.push_back(c);
        }
    return r;
}

}  // namespace

LineChart lineChart() {
    LineChart l;
    l.title = "Local CCA over time";
    l.xLabel = "time (s)";
    l.yLabel = "local CCA";
    for (const char* name : {"M_MFCC", "M_CCCAE"}) l.series.push_back({name, {1.5, 4.5, 7.5, 10.5}, {0.2, 0.5, 0.4, 0.6}, {}, {}, false});
    l.horizontalLines.push_back({0.16, "chance mean"});
    return l;
}

BoxPlot boxPlot() {
    BoxPlot b;
    b.title = "MUSHRA";
    b.names = {"Ground truth", "M_CCCAE"};
    b.samples = {{90, 95, 100}, {20, 50, 60, 70}};
    return b;
}

// The three forms of one chart: pdfinfo reads the PDF at the figure's size, the SVG parses as
// XML at that size, the PNG is the rasterised drawing pixel for pixel.
void expectThreeForms(const Figure& f, const std::string& stem) {
    SCOPED_TRACE(stem);
    writeFigure(stem, f);
    const std::vector<std::string> files = figureFiles(stem);
    ASSERT_EQ(files.size(), 3u);
    char size[64];
    std::snprintf(size, sizeof size, "%g x %g pts", f.width(), f.height());
    const std::string info = run("pdfinfo '" + files[0] + "'");
    EXPECT_NE(info.find("Pages:           1\n"), std::string::npos) << info;
    EXPECT_NE(info.find(std::string("Page size:       ") + size + "\n"), std::string::npos) << info;
    const std::string xml = run("python3 -c \"import sys, xml.dom.minidom as m; d = m.parse(sys.argv[1]); "
                                "print(d.documentElement.tagName, d.documentElement.getAttribute('width'))\" '" + files[1] + "'");
    char width[32];
    std::snprintf(width, sizeof width, "%gpt", f.width());
    EXPECT_EQ(xml, std::string("svg ") + width + "\n") << xml;
    EXPECT_NE(run("pdffonts '" + files[0] + "'").find("DejaVuSans"), std::string::npos) << "text is text in the PDF";
    const RgbImage png = decodePng(files[2]), drawn = rasterize(f);
    EXPECT_EQ(png.width, int(std::ceil(f.width() * kPngPixelsPerPoint)));
    EXPECT_EQ(png.width, drawn.width);
    EXPECT_EQ(png.height, drawn.height);
    EXPECT_EQ(png.rgb, drawn.rgb) << "the PNG is the rasterised drawing, pixel for pixel";
}

TEST(Plot, ThePdfSvgAndPngAreOneDrawing) {
    TempDir tmp;
    expectThreeForms(drawBarChart(sdChart()), figureDir(tmp) + "/bars");
    expectThreeForms(drawLineChart(lineChart()), figureDir(tmp) + "/lines");
    expectThreeForms(drawBoxPlot(boxPlot()), figureDir(tmp) + "/box");
    EXPECT_EQ(drawBarChart(sdChart()).width(), 241.0) << "8.5 cm: one column of a two-column paper";
}

TEST(Plot, TheBytesDependOnlyOnTheDrawing) {
    TempDir tmp;
    writeFigure(tmp.file("a"), drawBarChart(sdChart()));
    writeFigure(tmp.file("other"), drawBoxPlot(boxPlot()));  // Cairo numbers SVG surfaces per process
    writeFigure(tmp.file("b"), drawBarChart(sdChart()));
    for (const char* ext : {".pdf", ".svg", ".png"}) EXPECT_EQ(readFile(tmp.file(std::string("a") + ext)), readFile(tmp.file(std::string("b") + ext))) << ext;
}

TEST(Plot, BarsHaveTheHeightOfTheirValues) {
    const BarChart chart = sdChart();
    ChartLayout layout;
    const Figure f = drawBarChart(chart, {}, &layout);
    const RgbImage img = rasterize(f);
    const double k = kPngPixelsPerPoint;
    const PlotArea& a = layout.area;
    ASSERT_GT(a.bottom - a.top, 80);  // the data keeps most of the height
    for (size_t s = 0; s < chart.series.size(); ++s)
        for (size_t g = 0; g < chart.groups.size(); ++g) {
            const Box& r = layout.bars[s][g];
            EXPECT_NEAR(r.y0, a.bottom - chart.values[s][g] / 0.25 * (a.bottom - a.top), 1e-9);
            const int x = int((r.x0 + r.x1) / 2 * k);
            const int top = int(std::ceil(r.y0 * k)) + 1, below = int(std::floor(r.y1 * k)) - 2;
            EXPECT_EQ(img.at(x, top), seriesColour(chart.series[s])) << chart.series[s] << " " << chart.groups[g];
            EXPECT_EQ(img.at(x, below), seriesColour(chart.series[s]));
            EXPECT_NE(img.at(x, int(std::floor(r.y0 * k)) - 2), seriesColour(chart.series[s])) << "above the bar's top";
        }
    for (size_t s = 1; s < chart.series.size(); ++s) EXPECT_LE(layout.bars[s - 1][0].x1, layout.bars[s][0].x0);
}

TEST(Plot, ConsistentColoursPerSystem) {
    EXPECT_EQ(seriesColour("cccae"), seriesColour("CCCAE"));
    EXPECT_EQ(seriesColour("cccae"), seriesColour(systemLabel("cccae")));
    EXPECT_EQ(seriesColour("cccae_pf"), seriesColour("M_CCCAE + post-filter"));
    EXPECT_EQ(seriesColour("groundtruth"), seriesColour("Ground truth"));
    EXPECT_NE(seriesColour("cccae"), seriesColour("mfcc"));
    EXPECT_NE(seriesColour("cccae"), seriesColour("cccae_pf"));
    const Rgb base = seriesColour("mfcc"), post = seriesColour("mfcc_pf");
    EXPECT_LT(post.r + post.g + post.b, base.r + base.g + base.b);  // darker shade, same system
    EXPECT_EQ(seriesColour("some new system"), seriesColour("some new system"));
}

TEST(Plot, EveryFigureOfAReportKeepsItsTextInsideAndApart) {
    TempDir tmp;
    const std::string dir = figureDir(tmp);
    for (std::size_t windows : {2u, 3u, 40u}) {
        const std::vector<ReportFigure> figures = reportFigures(sampleResults(windows));
        std::set<std::string> names;
        for (const ReportFigure& f : figures) {
            names.insert(f.name);
            expectCleanLayout(f.figure, f.name + " with " + std::to_string(windows) + " windows");
            EXPECT_FALSE(f.caption.empty());
            EXPECT_EQ(f.caption.find('\n'), std::string::npos) << "one sentence, one line";
            if (windows == 2) writeFigure(dir + "/" + f.name, f.figure);
        }
        EXPECT_EQ(names, (std::set<std::string>{"sd", "local_cca_test", "table1_test", "table2_test", "lag"}));
    }
    // A MUSHRA-like boxplot with the paper's names, and a chart squeezed to half a column.
    BoxPlot box;
    box.title = "MUSHRA scores (12 participants)";
    box.yLabel = "score";
    box.yMin = 0, box.yMax = 100;
    for (const SystemInfo& s : systemRegistry()) box.names.push_back(s.label), box.samples.push_back({10, 40, 50, 60, 95});
    const Figure boxes = drawBoxPlot(box, {2 * kColumnWidth + 8, 200});
    expectCleanLayout(boxes, "boxplot");
    writeFigure(dir + "/boxplot", boxes);
    BarChart narrow = sdChart();
    narrow.title = "Table 2 (test): local CCA of predictions with ground truth, a title longer than its figure";
    expectCleanLayout(drawBarChart(narrow, {130, 200}), "narrow bar chart");
}

TEST(Plot, FewPointsGetMarkersAndTheLabelsAreThePapersNames) {
    const std::vector<ReportFigure> figures = reportFigures(sampleResults(2));
    std::set<std::string> allowed = {"Ground truth", "chance", "chance mean", "chance 95th percentile"};
    for (const SystemInfo& s : systemRegistry()) allowed.insert(s.label);
    for (const ReportFigure& f : figures) {
        if (f.name == "lag" || f.name == "table1_test") continue;
        std::set<std::string> legend;
        for (const TextItem& t : f.figure.texts())
            if (t.role == TextRole::Legend) legend.insert(t.text);
        for (const std::string& l : legend) EXPECT_TRUE(allowed.count(l)) << f.name << ": '" << l << "' is not a paper name";
        for (const SystemInfo& s : systemRegistry()) EXPECT_TRUE(legend.count(s.label)) << f.name << " lacks " << s.label;
        if (f.name == "local_cca_test") {
            int circles = 0;
            for (const Figure::Op& op : f.figure.ops()) circles += op.kind == Figure::Op::Circle;
            EXPECT_EQ(circles, int(systemRegistry().size()) * (2 + 1)) << "a marker per window and per legend entry";
        }
    }
    // A subscript is drawn smaller than the letters it replaces, and the recorded text is the name.
    EXPECT_LT(figureTextWidth("M_MFCC", 8), figureTextWidth("MMFCC", 8));
}

TEST(Plot, FailedWriteLeavesTheEarlierFilesUntouched) {
    TempDir tmp;
    const std::string stem = tmp.file("fig");
    for (const std::string& f : figureFiles(stem)) writeFile(f, "earlier figure");
    // Block the temporary name writeFileAtomically uses for the PNG, so its write fails.
    std::filesystem::create_directory(stem + ".png.tmp-" + std::to_string(::getpid()));
    EXPECT_THROW(writeFigure(stem, drawBarChart(sdChart())), InputError);
    EXPECT_EQ(readFile(stem + ".png"), "earlier figure");
    const std::string missing = tmp.file("no/such/dir/fig");
    try {
        writeFigure(missing, drawBarChart(sdChart()));
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(tmp.file("no")));
}

TEST(Plot, BadInputIsRejectedWithTheChartNamed) {
    auto message = [](auto&& draw) {
        try {
            draw();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message([] { Figure(0, 10); }).find("outside 1..5000 pt"), std::string::npos);
    EXPECT_NE(message([] { Figure(1e6, 10); }).find("outside"), std::string::npos);
    BarChart c = sdChart();
    c.values[2].pop_back();
    std::string m = message([&] { drawBarChart(c); });
    EXPECT_NE(m.find("bar chart 'SD of head rotation'"), std::string::npos) << m;
    EXPECT_NE(m.find("M_AE"), std::string::npos) << m;
    BarChart nan = sdChart();
    for (auto& row : nan.values) row.assign(3, std::nan(""));
    m = message([&] { drawBarChart(nan); });
    EXPECT_NE(m.find("no finite value"), std::string::npos) << m;
    LineChart l;
    l.title = "curves";
    l.series.push_back({"M_MFCC", {}, {}, {}, {}, false});
    m = message([&] { drawLineChart(l); });
    EXPECT_NE(m.find("line chart 'curves'"), std::string::npos) << m;
    EXPECT_NE(m.find("series 'M_MFCC'"), std::string::npos) << m;
    EXPECT_NE(m.find("empty"), std::string::npos) << m;
    l.series[0] = {"M_MFCC", {1, 2, 3}, {NAN, NAN, NAN}, {}, {}, false};
    EXPECT_NE(message([&] { drawLineChart(l); }).find("no finite value"), std::string::npos);
    l.series[0] = {"M_MFCC", {1, 2, 3}, {1, 2}, {}, {}, false};
    EXPECT_NE(message([&] { drawLineChart(l); }).find("2 y values"), std::string::npos);
    BoxPlot b;
    b.names = {"a", "b"};
    b.samples = {{1, 2}};
    EXPECT_NE(message([&] { drawBoxPlot(b); }).find("box plot"), std::string::npos);
    m = message([] { drawBarChart(sdChart(), {40, 30}); });
    EXPECT_NE(m.find("too small for its labels"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";
    EXPECT_NE(message([] { drawBarChart(sdChart(), {0, 0}); }).find("outside 1..5000 pt"), std::string::npos);
    // A chart that cannot be drawn replaces nothing.
    TempDir tmp;
    const std::string stem = tmp.file("fig");
    writeFigure(stem, drawLineChart(lineChart()));
    const std::string before = readFile(stem + ".pdf") + readFile(stem + ".svg") + readFile(stem + ".png");
    EXPECT_THROW(writeFigure(stem, drawLineChart(l)), InputError);
    EXPECT_EQ(readFile(stem + ".pdf") + readFile(stem + ".svg") + readFile(stem + ".png"), before);
}

TEST(Plot, BoxSummaryMatchesTukey) {
    // numpy.percentile([1..9, 30], [25, 50, 75]) = 3.25, 5.5, 7.75; IQR 4.5 → fences -3.5, 14.5.
    BoxSummary b = boxSummary({1, 2, 3, 4, 5, 6, 7, 8, 9, 30, NAN});
    EXPECT_DOUBLE_EQ(b.q1, 3.25);
    EXPECT_DOUBLE_EQ(b.median, 5.5);
    EXPECT_DOUBLE_EQ(b.q3, 7.75);
    EXPECT_DOUBLE_EQ(b.whiskerLow, 1);
    EXPECT_DOUBLE_EQ(b.whiskerHigh, 9);
    ASSERT_EQ(b.outliers.size(), 1u);
    EXPECT_DOUBLE_EQ(b.outliers[0], 30);
    EXPECT_EQ(b.count, 10);
}

TEST(Plot, BoxesSitAtTheirQuartiles) {
    BoxPlot b;
    b.title = "MUSHRA";
    b.yLabel = "rating";
    b.names = {"Ground truth", "M_CCCAE"};
    b.samples = {{10, 20, 30, 40, 50}, {0, 40, 45, 50, 55, 60, 100}};
    const Rgb colours[2] = {{200, 30, 30}, {30, 60, 200}};
    b.colours = {{"Ground truth", colours[0]}, {"M_CCCAE", colours[1]}};
    b.yMin = 0, b.yMax = 100;
    ChartLayout layout;
    const Figure f = drawBoxPlot(b, {}, &layout);
    const double quartiles[2][2] = {{20, 40}, {42.5, 57.5}};  // q1, q3
    for (int i = 0; i < 2; ++i) {
        const Box& r = layout.bars[0][size_t(i)];
        EXPECT_NEAR(r.y1, layout.area.yAt(quartiles[i][0]), 1e-9);
        EXPECT_NEAR(r.y0, layout.area.yAt(quartiles[i][1]), 1e-9);
    }
    const RgbImage img = rasterize(f);
    const double k = kPngPixelsPerPoint;
    const Box& r = layout.bars[0][1];
    const Rgb fill = img.at(int((r.x0 + r.x1) / 2 * k), int((r.y0 * 0.25 + r.y1 * 0.75) * k));
    EXPECT_TRUE(fill.r >= colours[1].r && fill.b >= colours[1].b && !(fill == kWhite)) << "the fill is the box's colour lightened";
    int ring = 0;  // the outlier 100 drawn as a ring at its value
    const int cx = int((r.x0 + r.x1) / 2 * k), cy = int(layout.area.yAt(100) * k);
    for (int dy = -6; dy <= 6; ++dy)
        for (int dx = -6; dx <= 6; ++dx) ring += !(img.at(cx + dx, cy + dy) == kWhite);
    EXPECT_GT(ring, 8);
}
