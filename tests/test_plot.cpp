// Plotting: PNG validity (decoded back), bar heights at the right pixels, atomic writes,
// and a figure set written for a human to look at (HEADMOTION_PLOT_DIR keeps them).
#include "headmotion/error.h"
#include "headmotion/plot.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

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

struct Decoded {
    int w = 0, h = 0;
    std::vector<uint8_t> rgb;
    Rgb at(int x, int y) const {
        const uint8_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
        return {p[0], p[1], p[2]};
    }
};

Decoded decodePng(const std::string& path) {
    const std::string bytes = readFile(path);
    Decoded d;
    int comp = 0;
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &d.w, &d.h, &comp, 3);
    if (!px) return d;
    d.rgb.assign(px, px + static_cast<size_t>(d.w) * d.h * 3);
    stbi_image_free(px);
    return d;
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
    c.series = {"truth", "mfcc", "ae", "cccae", "cccae_pf"};
    c.values = {{0.10, 0.20, 0.05}, {0.04, 0.08, 0.02}, {0.06, 0.11, 0.03}, {0.09, 0.17, 0.045}, {0.085, 0.16, 0.04}};
    c.yMin = 0;
    c.yMax = 0.25;
    return c;
}

}  // namespace

TEST(Plot, PngDecodesToTheCanvasPixels) {
    TempDir tmp;
    Canvas c(37, 23, {10, 20, 30});
    c.fillRect(5, 6, 9, 11, {200, 100, 50});
    c.setPixel(36, 22, {1, 2, 3});
    const std::string path = tmp.file("c.png");
    writePng(path, c);
    const std::string bytes = readFile(path);
    ASSERT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    Decoded d = decodePng(path);
    ASSERT_EQ(d.w, 37);
    ASSERT_EQ(d.h, 23);
    EXPECT_EQ(d.rgb, c.rgb());  // lossless, byte for byte
    EXPECT_EQ(d.at(5, 6), (Rgb{200, 100, 50}));
    EXPECT_EQ(d.at(9, 6), (Rgb{10, 20, 30}));  // half-open rectangle
    EXPECT_EQ(d.at(36, 22), (Rgb{1, 2, 3}));
}

TEST(Plot, BarsHaveTheHeightOfTheirValues) {
    TempDir tmp;
    const BarChart chart = sdChart();
    ChartLayout layout;
    Canvas canvas = drawBarChart(chart, 960, 600, &layout);
    const std::string path = figureDir(tmp) + "/bars.png";
    writePng(path, canvas);
    Decoded d = decodePng(path);
    ASSERT_EQ(d.w, 960);
    ASSERT_EQ(d.h, 600);
    const PlotArea& a = layout.area;
    ASSERT_GT(a.bottom - a.top, 300);  // the data keeps most of the height
    for (size_t s = 0; s < chart.series.size(); ++s)
        for (size_t g = 0; g < chart.groups.size(); ++g) {
            const PixelRect& r = layout.bars[s][g];
            const Rgb colour = seriesColour(chart.series[s]);
            const int x = (r.x0 + r.x1) / 2;
            // Scan the column from the axis upwards: the run of bar colour must end at the
            // height the value maps to (y range 0..0.25 over the data rectangle), ±1 pixel.
            int y = a.bottom - 1;
            while (y >= a.top && d.at(x, y) == colour) --y;
            const double expectedTop = a.bottom - chart.values[s][g] / 0.25 * (a.bottom - a.top);
            EXPECT_NEAR(y + 1, expectedTop, 1.0) << chart.series[s] << " " << chart.groups[g];
            EXPECT_GT(a.bottom - 1 - y, 20);  // a visible bar, not a stray pixel
        }
    // Bars of one group are side by side, in series order, and do not overlap.
    for (size_t s = 1; s < chart.series.size(); ++s) EXPECT_LE(layout.bars[s - 1][0].x1, layout.bars[s][0].x0);
}

TEST(Plot, ConsistentColoursPerSystem) {
    EXPECT_EQ(seriesColour("cccae"), seriesColour("CCCAE"));
    EXPECT_NE(seriesColour("cccae"), seriesColour("mfcc"));
    EXPECT_NE(seriesColour("cccae"), seriesColour("ae"));
    EXPECT_NE(seriesColour("cccae"), seriesColour("cccae_pf"));
    const Rgb base = seriesColour("mfcc"), post = seriesColour("mfcc_pf");
    EXPECT_LT(post.r + post.g + post.b, base.r + base.g + base.b);  // darker shade, same system
    EXPECT_EQ(seriesColour("some new system"), seriesColour("some new system"));
}

TEST(Plot, FailedWriteLeavesTheEarlierFileUntouched) {
    TempDir tmp;
    const std::string path = tmp.file("fig.png");
    writeFile(path, "earlier figure");
    // Block the temporary name writeFileAtomically uses, so the write itself fails.
    const std::string blocker = path + ".tmp-" + std::to_string(::getpid());
    std::filesystem::create_directory(blocker);
    EXPECT_THROW(writePng(path, drawBarChart(sdChart())), InputError);
    EXPECT_EQ(readFile(path), "earlier figure");
    // Into a folder that does not exist: an error naming the path, nothing created.
    const std::string missing = tmp.file("no/such/dir/fig.png");
    try {
        writePng(missing, Canvas(4, 4));
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(missing));
}

TEST(Plot, BadInputIsRejectedWithTheChartNamed) {
    EXPECT_THROW(Canvas(0, 10), InputError);
    EXPECT_THROW(Canvas(100000, 100000), InputError);
    BarChart c = sdChart();
    c.values[2].pop_back();
    try {
        drawBarChart(c);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("SD of head rotation"), std::string::npos) << m;
        EXPECT_NE(m.find("ae"), std::string::npos) << m;
    }
    LineChart l;
    l.series.push_back({"mfcc", {1, 2, 3}, {1, 2}, {}, {}, false});
    EXPECT_THROW(drawLineChart(l), InputError);
    BoxPlot b;
    b.names = {"a", "b"};
    b.samples = {{1, 2}};
    EXPECT_THROW(drawBoxPlot(b), InputError);
    EXPECT_THROW(drawBarChart(sdChart(), 40, 30), InputError);  // no room for the labels
}

TEST(Plot, TextAndLinesLandWhereAsked) {
    Canvas c(60, 30);
    c.text(2, 3, "I", kBlack);
    // 'I' is ".###." on its top row: ink at x = 2+1..2+3 on row 3, none at x = 2.
    EXPECT_EQ(c.pixel(3, 3), kBlack);
    EXPECT_EQ(c.pixel(5, 3), kBlack);
    EXPECT_EQ(c.pixel(2, 3), kWhite);
    EXPECT_EQ(Canvas::textWidth("ab", 2), (2 * 6 - 1) * 2);
    Canvas v(30, 40);
    v.textVertical(0, 0, "I", kBlack, 1);  // the top of the glyph faces left
    EXPECT_EQ(v.pixel(0, 5 - 1 - 1), kBlack);
    EXPECT_EQ(v.pixel(0, 5 - 1 - 0), kWhite);
    Canvas l(20, 20);
    l.line(0, 10, 19, 10, {255, 0, 0}, 3);
    EXPECT_EQ(l.pixel(10, 9), (Rgb{255, 0, 0}));
    EXPECT_EQ(l.pixel(10, 11), (Rgb{255, 0, 0}));
    EXPECT_EQ(l.pixel(10, 12), kWhite);
    l.line(-1e300, 0, 1e300, 19, kBlack);  // absurd coordinates: clipped, no endless loop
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

TEST(Plot, LineChartAndBoxPlotRender) {
    TempDir tmp;
    const std::string dir = figureDir(tmp);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1);
    LineChart l;
    l.title = "Local CCA over time";
    l.xLabel = "time (s)";
    l.yLabel = "local CCA";
    for (const char* name : {"mfcc", "ae", "cccae"}) {
        LineSeries s;
        s.name = name;
        for (int i = 0; i < 23; ++i) {
            s.x.push_back(1.5 + 3 * i);
            s.y.push_back(std::clamp(0.55 + 0.1 * n(rng), 0.0, 1.0));
        }
        l.series.push_back(s);
    }
    LineSeries chance;
    chance.name = "chance";
    chance.dashed = true;
    for (int i = 0; i < 23; ++i) {
        chance.x.push_back(1.5 + 3 * i);
        chance.y.push_back(0.6);
        chance.bandLow.push_back(0.45);
        chance.bandHigh.push_back(0.78);
    }
    l.series.push_back(chance);
    l.verticalMarkers.push_back({48.0, "test split"});
    l.horizontalLines.push_back({0.6, "chance mean"});
    l.yMin = 0;
    l.yMax = 1;
    ChartLayout layout;
    Canvas lc = drawLineChart(l, 960, 600, &layout);
    // The marker is drawn at its x (dashed black), the band tints the chance range.
    const int mx = static_cast<int>(std::lround(layout.area.xPixel(48.0)));
    int black = 0;
    for (int y = layout.area.top; y < layout.area.bottom; ++y)
        for (int dx = -1; dx <= 1; ++dx) black += lc.pixel(mx + dx, y) == kBlack;
    EXPECT_GT(black, (layout.area.bottom - layout.area.top) / 3);
    writePng(dir + "/lines.png", lc);
    EXPECT_EQ(decodePng(dir + "/lines.png").w, 960);

    // Two boxes of known quartiles (numpy's linear interpolation): {10..50} has 20, 30, 40 and no
    // outliers; the second 42.5, 50, 57.5, whiskers at 40 and 60 and the outliers 0 and 100.
    BoxPlot b;
    b.title = "MUSHRA";
    b.yLabel = "rating";
    b.names = {"truth", "cccae"};
    b.samples = {{10, 20, 30, 40, 50}, {0, 40, 45, 50, 55, 60, 100}};
    const Rgb colours[2] = {{200, 30, 30}, {30, 60, 200}};
    b.colours = {{"truth", colours[0]}, {"cccae", colours[1]}};
    b.yMin = 0;
    b.yMax = 100;
    ChartLayout boxLayout;
    const Canvas box = drawBoxPlot(b, 960, 600, &boxLayout);
    const PlotArea& area = boxLayout.area;
    const double quartiles[2][5] = {{10, 20, 30, 40, 50}, {40, 42.5, 50, 57.5, 60}};  // whisker, q1, median, q3, whisker
    const double slot = double(area.right - area.left) / 2;
    for (int i = 0; i < 2; ++i) {
        SCOPED_TRACE(b.names[std::size_t(i)]);
        auto row = [&](double v) { return int(std::lround(area.yPixel(v))); };
        const int q1 = row(quartiles[i][1]), median = row(quartiles[i][2]), q3 = row(quartiles[i][3]);
        const int centre = int(std::lround(area.left + slot * (i + 0.5)));
        const int x = centre + int(0.7 * std::min(slot * 0.3, 50.0));  // inside the box, beside the whisker caps
        const Rgb edge = colours[i], fill = box.pixel(x, (q3 + median) / 2);
        EXPECT_EQ(box.pixel(x, q3), edge) << "the box's top edge at q3";
        EXPECT_EQ(box.pixel(x, q1), edge) << "the box's bottom edge at q1";
        EXPECT_EQ(box.pixel(x, median), kBlack) << "the median line";
        EXPECT_EQ(box.pixel(x, q3 - 3), kWhite) << "nothing above q3 beside the whisker";
        EXPECT_EQ(box.pixel(x, q1 + 3), kWhite) << "nothing below q1 beside the whisker";
        EXPECT_FALSE(fill == kWhite || fill == edge || fill == kBlack);
        EXPECT_TRUE(fill.r >= edge.r && fill.g >= edge.g && fill.b >= edge.b) << "the fill is the box's colour lightened";
        for (int y = q3 + 3; y <= q1 - 3; ++y)
            if (std::abs(y - median) > 2) ASSERT_EQ(box.pixel(x, y), fill) << "row " << y << " inside the box";
        // The whiskers run from the box to their ends along the centre, and stop there.
        EXPECT_EQ(box.pixel(centre, (row(quartiles[i][4]) + q3) / 2), edge);
        EXPECT_EQ(box.pixel(centre, (row(quartiles[i][0]) + q1) / 2), edge);
        EXPECT_EQ(box.pixel(centre + 3, row(quartiles[i][4]) - 6), kWhite) << "above the upper whisker";
    }
    // The second box's outliers are drawn as rings around their values.
    const int secondCentre = int(std::lround(area.left + slot * 1.5));
    for (double outlier : {0.0, 100.0}) {
        int ring = 0;
        for (int dy = -5; dy <= 5; ++dy)
            for (int dx = -5; dx <= 5; ++dx) ring += box.pixel(secondCentre + dx, int(std::lround(area.yPixel(outlier))) + dy) == colours[1];
        EXPECT_GT(ring, 8) << "outlier " << outlier;
    }
    writePng(dir + "/box.png", box);
    BarChart v = sdChart();
    v.title = "SD of velocity";
    v.yLabel = "SD (rad/s)";
    v.yMax = kAuto;
    writePng(dir + "/figure2.png", sideBySide({drawBarChart(sdChart(), 640, 480), drawBarChart(v, 640, 480)}, 10));
    EXPECT_EQ(decodePng(dir + "/figure2.png").w, 1290);
}
