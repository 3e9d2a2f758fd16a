// The report's figures, drawn once and written as PDF, SVG and PNG with Cairo.
//
//   BarChart b; b.groups = {"rx", "ry", "rz"}; b.series = {"M_MFCC", "M_CCCAE"}; ...
//   Figure f = drawBarChart(b);                 // a recorded drawing, in points (1/72 inch)
//   writeFigure("figures/sd", f);               // sd.pdf, sd.svg, sd.png (atomic, each)
//
// Units and style. A Figure is measured in points; the default chart is one column of a
// two-column paper wide (kColumnWidth, 8.5 cm) and figureStyle() is the one style every chart
// uses (DejaVu Sans, 7 pt ticks and legend, 8 pt axis titles and title, 0.9 pt series lines),
// so figures read at 100 % in a paper and match each other. Side-by-side panels (sideBySide)
// make a figure for the full text width. The PNG is rasterised at kPngPixelsPerPoint (2x a
// 96-dpi screen, 192 dpi), the PDF and SVG are vector with real text.
//
// Charts:
//   drawBarChart   grouped bars with optional error bars (Figure 2: SD per axis per system);
//   drawLineChart  series over x with optional bands, vertical markers and horizontal
//                  reference lines (local CCA over time); fewer than 4 points get markers;
//   drawBoxPlot    Tukey boxplots (MUSHRA ratings).
// Layout is measured, never guessed: titles wrap to the width, tick labels thin out, category
// labels wrap at spaces and then shrink, legends and reference-line labels sit outside the data
// (right of it, or below it in rows when the right has no room). Text that still cannot fit is
// an InputError naming the chart. A name's "_X" with X upper-case letters is a subscript, as in
// the paper's M_CCCAE; the recorded text is the name as given.
//
// Series colours come from seriesColour(name): system ids and the paper's labels (systems.h)
// get the registry's colour, so a system looks the same in every figure and in the viewer.
// Bad input (an empty chart, mismatched shapes, no finite value, a size below the labels' room
// or above 5000 pt) throws InputError naming the chart. NaN values are not drawn.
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

constexpr double kColumnWidth = 241.0;       // 8.5 cm in points: one column of a two-column paper
constexpr double kDefaultHeight = 180.0;     // 6.35 cm
constexpr double kPngPixelsPerPoint = 192.0 / 72.0;

struct Point {
    double x = 0, y = 0;
};
// A box in figure coordinates (points, y down), half-open.
struct Box {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
    bool contains(const Box& o) const { return o.x0 >= x0 && o.x1 <= x1 && o.y0 >= y0 && o.y1 <= y1; }
    bool contains(Point p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};

// The one style of every figure.
struct FigureStyle {
    std::string font = "DejaVu Sans";
    double titleSize = 8, labelSize = 8, tickSize = 7, legendSize = 7;
    double seriesWidth = 0.9, axisWidth = 0.6, gridWidth = 0.35, markerRadius = 1.8;
    double dash = 3, dot = 1;  // dash and gap length of dashed and dotted lines
    double pad = 4;    // around the figure and between blocks
    Rgb axis{60, 60, 60}, grid{225, 225, 225}, text = kBlack;
};
const FigureStyle& figureStyle();

enum class TextRole { Title, AxisTitle, Tick, Category, Legend, Label };
struct TextItem {
    std::string text;
    Box box;           // the measured extent as drawn (font ascent to descent, advance width)
    double size = 8;   // points
    bool vertical = false;  // rotated to read bottom to top
    TextRole role = TextRole::Label;
};

// A recorded drawing: shapes and text in points, replayed on each output surface, so the PDF,
// the SVG and the PNG are the same drawing. Also keeps where its text, legends and data went,
// for layout checks.
class Figure {
public:
    Figure(double width, double height);  // 1..5000 points each way, else InputError
    double width() const { return width_; }
    double height() const { return height_; }

    void fillRect(const Box& b, Rgb c, double alpha = 1);
    void strokeRect(const Box& b, Rgb c, double lineWidth);
    // dash > 0: dashes and gaps of that length (points).
    void polyline(const std::vector<Point>& pts, Rgb c, double lineWidth, double dash = 0);
    void fillPolygon(const std::vector<Point>& pts, Rgb c, double alpha);
    void circle(Point centre, double radius, Rgb c, bool filled, double lineWidth = 0.6);
    // Text with its box's top-left at (x, y) (vertical: the rotated box's top-left); returns the box.
    Box text(const std::string& s, double x, double y, double size, TextRole role, Rgb c = kBlack, bool vertical = false);
    // Clips later shapes to `b` until unclip() (text is never clipped: it is laid out to fit).
    void clip(const Box& b);
    void unclip();

    // What was laid out: every text box, legend boxes and each series' drawn points.
    const std::vector<TextItem>& texts() const { return texts_; }
    std::vector<Box> legends;
    std::vector<std::vector<Point>> dataPoints;
    // Copies `other` into this figure with its top-left at (x, y).
    void place(const Figure& other, double x, double y);

    struct Op;
    const std::vector<Op>& ops() const { return ops_; }

private:
    double width_, height_;
    std::vector<Op> ops_;
    std::vector<TextItem> texts_;
};

struct Figure::Op {
    enum Kind { FillRect, StrokeRect, Polyline, FillPolygon, Circle, Text, Clip, Unclip } kind;
    std::vector<Point> pts;
    Rgb colour;
    double alpha = 1, width = 0, size = 0, dash = 0;
    bool filled = false, vertical = false;
    std::string text;
};

// Advance width and line height (ascent + descent) of text at `size` points, as drawn.
double figureTextWidth(const std::string& s, double size);
double figureLineHeight(double size);

// 8-bit RGB pixels of the figure at `pixelsPerPoint`.
struct RgbImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  // row-major, 3 bytes a pixel
    Rgb at(int x, int y) const;
};
RgbImage rasterize(const Figure& f, double pixelsPerPoint = kPngPixelsPerPoint);

// Writes stem.pdf, stem.svg and stem.png, each through writeFileAtomically, so an earlier file
// survives a failure; InputError naming the path. The bytes depend only on the drawing.
void writeFigure(const std::string& stem, const Figure& f);
// The three files writeFigure writes, in that order.
std::vector<std::string> figureFiles(const std::string& stem);

// The colour of a named series, the same in every chart and in the viewer: a system id or the
// paper's label (systems.h) gets the registry's colour; ground truth ("truth", "groundtruth",
// "gt", "Ground truth") near-black, "chance" grey, features (fbank, f0e, waveform) fixed hues;
// a suffix "_pf", "-pf", "+pf", "_postfilter" or " + post-filter" a darker shade of the same hue;
// other names hash into a fixed palette. Matching ignores case.
Rgb seriesColour(const std::string& name);

// Panels placed left to right (top-aligned), `gap` points apart.
Figure sideBySide(const std::vector<Figure>& panels, double gap = 8);
// Panels in rows of `columns`, left to right then top to bottom, each row as tall as its tallest.
Figure gridOf(const std::vector<Figure>& panels, int columns, double gap = 8);

// Where a chart put its data, so callers (and tests) can map values to points.
struct PlotArea {
    double left = 0, top = 0, right = 0, bottom = 0;  // the data rectangle in points
    double xMin = 0, xMax = 1, yMin = 0, yMax = 1;
    double xAt(double x) const;
    double yAt(double y) const;
    Box box() const { return {left, top, right, bottom}; }
};
struct ChartLayout {
    PlotArea area;
    std::vector<std::vector<Box>> bars;  // bar charts: [series][group]; box plots: [0][box]
};

constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();

struct FigureSize {
    double width = kColumnWidth, height = kDefaultHeight;
};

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
    bool reference = false;  // a level drawn across, not measured points: no markers however few
};
struct MarkerLine {
    double at = 0;      // x for vertical markers, y for horizontal reference lines
    std::string label;  // vertical: above the data at its x; horizontal: in the legend
    Rgb colour{110, 110, 110};
    bool dotted = false;  // horizontal lines: dotted instead of dashed, to tell two apart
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

Figure drawBarChart(const BarChart& chart, FigureSize size = {}, ChartLayout* layout = nullptr);
Figure drawLineChart(const LineChart& chart, FigureSize size = {}, ChartLayout* layout = nullptr);
Figure drawBoxPlot(const BoxPlot& chart, FigureSize size = {}, ChartLayout* layout = nullptr);

}  // namespace headmotion
