// Small software plotting to PNG for the report's figures: no GL, no outside plot library.
//
//   Canvas c(640, 480);                        // RGB, white; (0,0) is the top-left pixel
//   c.fillRect(10, 10, 50, 80, {200, 0, 0});   // half-open [x0,x1) x [y0,y1), clipped
//   c.line(0, 0, 639, 479, kBlack, 2);         // thickness in pixels, optional dash length
//   c.text(20, 20, "local CCA", kBlack, 2);    // built-in 5x7 bitmap font, integer scale
//   writePng("fig.png", c);                    // atomic: an earlier file survives a failure
//
// Charts render into a Canvas (compose several with sideBySide, write with writePng):
//   drawBarChart   grouped bars, e.g. the paper's Figure 2 (SD per axis per system);
//   drawLineChart  several series over x with optional shaded bands, vertical markers and
//                  horizontal reference lines (local CCA over time per system);
//   drawBoxPlot    Tukey boxplots (median, quartile box, whiskers at 1.5 IQR, outliers), e.g.
//                  MUSHRA ratings per system.
// Each series is coloured by seriesColour(name), so a system has the same colour in every
// chart of a report; an explicit colour in the chart overrides it. NaN values are not drawn.
// Bad input (mismatched shapes, hostile sizes) throws InputError naming the chart.
#pragma once
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace headmotion {

struct Rgb {
    uint8_t r = 0, g = 0, b = 0;
    friend bool operator==(const Rgb&, const Rgb&) = default;
};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kWhite{255, 255, 255};

class Canvas {
public:
    // 1..16384 pixels each way, else InputError.
    Canvas(int width, int height, Rgb background = kWhite);

    int width() const { return width_; }
    int height() const { return height_; }
    Rgb pixel(int x, int y) const;  // background colour outside the canvas
    const std::vector<uint8_t>& rgb() const { return rgb_; }  // row-major, 3 bytes a pixel

    // All drawing is clipped to the canvas.
    void setPixel(int x, int y, Rgb c);
    void blendPixel(int x, int y, Rgb c, double alpha);  // alpha in [0,1]
    void fillRect(int x0, int y0, int x1, int y1, Rgb c);
    void blendRect(int x0, int y0, int x1, int y1, Rgb c, double alpha);
    void rect(int x0, int y0, int x1, int y1, Rgb c);  // 1-pixel outline of the same box
    // A line through pixel centres; dash > 0 draws dash pixels on, dash pixels off.
    void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1, int dash = 0);
    void circle(int cx, int cy, int radius, Rgb c, bool filled);
    // Text with its top-left corner at (x, y); '\n' is not special; non-ASCII shows as '?'.
    void text(int x, int y, const std::string& s, Rgb c, int scale = 1);
    // Text rotated 90 degrees counter-clockwise (reads bottom to top), its bounding box's
    // top-left at (x, y): textHeight wide, textWidth tall.
    void textVertical(int x, int y, const std::string& s, Rgb c, int scale = 1);
    static int textWidth(const std::string& s, int scale = 1);
    static int textHeight(int scale = 1);  // including descenders
    // Copies `other` with its top-left at (x, y).
    void blit(const Canvas& other, int x, int y);

private:
    int width_, height_;
    std::vector<uint8_t> rgb_;
};

// PNG bytes of the canvas (8-bit RGB).
std::vector<uint8_t> encodePng(const Canvas& canvas);
// Writes the PNG via writeFileAtomically; InputError naming the path on failure.
void writePng(const std::string& path, const Canvas& canvas);

// The colour of a named series, the same in every chart. Known systems get fixed colours
// (ground truth "truth"/"groundtruth"/"gt": near-black, "chance": grey, "mfcc": blue, "ae":
// orange, "cccae": green, "fbank", "f0e", "waveform"/"wave"); a suffix "_pf", "-pf", "+pf" or
// "_postfilter" gives a darker shade of the same hue; other names hash into a fixed palette.
// Matching ignores case.
Rgb seriesColour(const std::string& name);

// Canvases placed left to right (top-aligned) on a white canvas, `gap` pixels apart.
Canvas sideBySide(const std::vector<Canvas>& panels, int gap = 0);

// Where a chart put its data, so callers (and tests) can map values to pixels.
struct PlotArea {
    int left = 0, top = 0, right = 0, bottom = 0;  // the data rectangle, half-open in pixels
    double xMin = 0, xMax = 1, yMin = 0, yMax = 1;
    double xPixel(double x) const;  // continuous pixel coordinate of a data value
    double yPixel(double y) const;
};
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open
};
struct ChartLayout {
    PlotArea area;
    std::vector<std::vector<PixelRect>> bars;  // bar charts: [series][group]; boxes: [0][box]
};

constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();

struct BarChart {
    std::string title, xLabel, yLabel;
    std::vector<std::string> groups;  // categories along x, e.g. {"rx", "ry", "rz"}
    std::vector<std::string> series;  // one bar per series in each group; legend entries
    std::vector<std::vector<double>> values;  // values[series][group]
    // Optional error bars, absolute ends, same shape as values (empty = none).
    std::vector<std::vector<double>> errorLow, errorHigh;
    double yMin = kAuto, yMax = kAuto;  // kAuto: 0 (or the minimum if negative) .. a nice top
    std::map<std::string, Rgb> colours;  // overrides seriesColour by series name
};

struct LineSeries {
    std::string name;
    std::vector<double> x, y;
    std::vector<double> bandLow, bandHigh;  // optional shaded band, same length as x
    bool dashed = false;
};
struct MarkerLine {
    double at = 0;      // x for vertical markers, y for horizontal reference lines
    std::string label;  // drawn beside the line
};
struct LineChart {
    std::string title, xLabel, yLabel;
    std::vector<LineSeries> series;
    std::vector<MarkerLine> verticalMarkers;  // e.g. the train/test boundary
    std::vector<MarkerLine> horizontalLines;  // e.g. the chance mean
    double xMin = kAuto, xMax = kAuto, yMin = kAuto, yMax = kAuto;
    std::map<std::string, Rgb> colours;
};

struct BoxPlot {
    std::string title, xLabel, yLabel;
    std::vector<std::string> names;             // one box per name
    std::vector<std::vector<double>> samples;   // samples[box]; NaN ignored
    double yMin = kAuto, yMax = kAuto;          // e.g. 0..100 for MUSHRA
    std::map<std::string, Rgb> colours;
};

// Tukey summary used by drawBoxPlot: quartiles by linear interpolation (numpy's default),
// whiskers at the most extreme samples within 1.5 IQR of the box, outliers beyond.
struct BoxSummary {
    double q1 = 0, median = 0, q3 = 0, whiskerLow = 0, whiskerHigh = 0;
    std::vector<double> outliers;
    long count = 0;
};
BoxSummary boxSummary(std::vector<double> samples);

Canvas drawBarChart(const BarChart& chart, int width = 960, int height = 600, ChartLayout* layout = nullptr);
Canvas drawLineChart(const LineChart& chart, int width = 960, int height = 600, ChartLayout* layout = nullptr);
Canvas drawBoxPlot(const BoxPlot& chart, int width = 960, int height = 600, ChartLayout* layout = nullptr);

}  // namespace headmotion
