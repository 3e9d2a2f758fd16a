// Bar, line and box charts on a Figure. Every block (title, legend, axis titles, tick and
// category labels, marker labels) is measured first and the data rectangle is what is left, so
// no text leaves the figure or sits on the data.
#include "headmotion/plot.h"

#include "headmotion/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace headmotion {
namespace {

constexpr long kMaxItems = 10'000'000;
constexpr double kTickLen = 3, kSwatch = 12, kSwatchGap = 3, kLegendGap = 8, kMinArea = 20;
const char* const kEllipsis = "\xE2\x80\xA6";

const FigureStyle& st() { return figureStyle(); }

std::string chartName(const char* kind, const std::string& title) {
    return std::string(kind) + (title.empty() ? "" : " '" + title + "'");
}

Rgb colourOf(const std::string& name, const std::map<std::string, Rgb>& overrides) {
    auto it = overrides.find(name);
    return it != overrides.end() ? it->second : seriesColour(name);
}

Rgb lighten(Rgb c, double amount) {
    auto f = [amount](uint8_t v) { return static_cast<uint8_t>(std::lround(v + (255 - v) * amount)); };
    return {f(c.r), f(c.g), f(c.b)};
}

// ---- text fitting ---------------------------------------------------------------------------

// `s` as it fits in `maxWidth`: whole, or cut at a character boundary with an ellipsis.
std::string shortened(const std::string& s, double size, double maxWidth) {
    if (figureTextWidth(s, size) <= maxWidth) return s;
    std::string cut = s;
    while (!cut.empty()) {
        do cut.pop_back();
        while (!cut.empty() && (static_cast<unsigned char>(cut.back()) & 0xC0) == 0x80);
        if (figureTextWidth(cut + kEllipsis, size) <= maxWidth) return cut + kEllipsis;
    }
    return "";
}

// Greedy word wrap to `maxWidth`; a word longer than a line is shortened.
std::vector<std::string> wrapped(const std::string& s, double size, double maxWidth) {
    std::vector<std::string> lines;
    std::string line;
    size_t i = 0;
    while (i < s.size()) {
        size_t j = s.find(' ', i);
        if (j == std::string::npos) j = s.size();
        const std::string word = s.substr(i, j - i);
        i = j + 1;
        if (word.empty()) continue;
        const std::string candidate = line.empty() ? word : line + " " + word;
        if (figureTextWidth(candidate, size) <= maxWidth) line = candidate;
        else {
            if (!line.empty()) lines.push_back(line);
            line = shortened(word, size, maxWidth);
        }
    }
    if (!line.empty()) lines.push_back(line);
    return lines;
}

// ---- axes -----------------------------------------------------------------------------------

double niceStep(double range, int target) {
    if (!(range > 0) || !std::isfinite(range)) return 1;
    const double raw = range / std::max(target, 1);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double norm = raw / mag;
    return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
}

struct Axis {
    double lo, hi, step;
};

// Extends [lo, hi] to multiples of a nice step; a degenerate range gets a unit of room.
Axis niceAxis(double lo, double hi, int target, bool roundEnds) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
    if (hi < lo) std::swap(lo, hi);
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
        const double d = std::abs(hi) > 0 ? std::abs(hi) * 0.5 : 0.5;
        lo -= d, hi += d;
    }
    const double step = niceStep(hi - lo, target);
    if (roundEnds) {
        lo = std::floor(lo / step + 1e-9) * step;
        hi = std::ceil(hi / step - 1e-9) * step;
    }
    return {lo, hi, step};
}

// The axis with the chart's own limits where they are finite, its step recomputed for them.
Axis limitAxis(Axis axis, double min, double max, int target, const std::string& name, const char* message) {
    if (std::isfinite(min)) axis.lo = min;
    if (std::isfinite(max)) axis.hi = max;
    if (!(axis.hi > axis.lo)) failInput(name, "", message);
    axis.step = niceStep(axis.hi - axis.lo, target);
    return axis;
}

std::vector<double> ticksOf(const Axis& a) {
    std::vector<double> t;
    const double first = std::ceil(a.lo / a.step - 1e-9) * a.step;
    for (int i = 0; i < 1000; ++i) {
        const double v = first + i * a.step;
        if (v > a.hi + 1e-9 * a.step) break;
        t.push_back(std::abs(v) < 1e-12 * a.step ? 0.0 : v);
    }
    return t;
}

std::string tickLabel(double v, double step) {
    const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 8);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// How the y axis is ticked: from the chart's own limits or the data's range, with as many ticks
// as the data rectangle's height has room for (two label heights apart).
struct YSpec {
    double lo, hi, min, max;
    bool round;
};
Axis yAxisFor(const YSpec& s, double plotHeight, const std::string& name) {
    const int target = std::clamp(static_cast<int>(plotHeight / (2.2 * figureLineHeight(st().tickSize))), 2, 6);
    return limitAxis(niceAxis(s.lo, s.hi, target, s.round), s.min, s.max, target, name, "yMax must be above yMin");
}

// ---- legend ---------------------------------------------------------------------------------

struct LegendEntry {
    std::string name;
    Rgb colour;
    enum Kind { Swatch, Line } kind = Swatch;
    double dash = 0;
    bool band = false, markers = false;
};

double entryWidth(const LegendEntry& e) { return kSwatch + kSwatchGap + figureTextWidth(e.name, st().legendSize); }

// ---- the frame: every block measured, the data rectangle what is left --------------------------

struct FrameSpec {
    std::string name, title, xLabel, yLabel;
    std::vector<std::string> yTicks;     // labels of the y ticks
    std::vector<LegendEntry> legend;
    double xBlock = 0;                   // height of the x tick or category labels under the axis
    double rightOverhang = 0;            // how far the last x tick label reaches past the data
    int markerRows = 0;                  // rows of vertical-marker labels above the data
};

struct Frame {
    PlotArea area;
    std::vector<std::string> titleLines;
    bool legendRight = false;
    std::vector<std::vector<size_t>> legendRows;  // entries per row when below
    double legendTop = 0, legendLeft = 0;
};

Frame layoutFrame(const FrameSpec& s, double width, double height) {
    const double pad = st().pad;
    const double lhTitle = figureLineHeight(st().titleSize), lhLabel = figureLineHeight(st().labelSize);
    const double lhTick = figureLineHeight(st().tickSize), lhLegend = figureLineHeight(st().legendSize);
    Frame f;
    double top = pad;
    if (!s.title.empty()) {
        f.titleLines = wrapped(s.title, st().titleSize, width - 2 * pad);
        top += f.titleLines.size() * lhTitle + pad;
    }
    top += s.markerRows * (lhTick + 1);
    top += lhTick / 2;  // the top y tick label is centred on the top edge
    double maxTick = 0;
    for (const auto& t : s.yTicks) maxTick = std::max(maxTick, figureTextWidth(t, st().tickSize));
    const double left = pad + (s.yLabel.empty() ? 0 : lhLabel + 2) + maxTick + 2 + kTickLen;
    double right = width - pad - s.rightOverhang;
    double bottom = height - pad - (s.xLabel.empty() ? 0 : lhLabel + 2) - s.xBlock - kTickLen;

    // Legend: one column right of the data when it is narrow, else rows under everything.
    if (!s.legend.empty()) {
        double widest = 0;
        for (const auto& e : s.legend) widest = std::max(widest, entryWidth(e));
        const double rows = double(s.legend.size()) * (lhLegend + 1);
        if (widest + pad <= 0.32 * width && rows <= bottom - top) {
            f.legendRight = true;
            f.legendLeft = width - pad - widest;
            right = std::min(right, f.legendLeft - pad);
            f.legendTop = top;
        } else {
            std::vector<size_t> row;
            double x = 0;
            for (size_t i = 0; i < s.legend.size(); ++i) {
                const double w = entryWidth(s.legend[i]);
                if (w > width - 2 * pad) {
                    char size[64];
                    std::snprintf(size, sizeof size, "%.0f x %.0f pt", width, height);
                    failInput(s.name, "", std::string("figure ") + size + " is too small for its labels (legend entry '" +
                                              s.legend[i].name + "')");
                }
                if (!row.empty() && x + kLegendGap + w > width - 2 * pad) {
                    f.legendRows.push_back(row);
                    row.clear(), x = 0;
                }
                x += (row.empty() ? 0 : kLegendGap) + w;
                row.push_back(i);
            }
            f.legendRows.push_back(row);
            bottom -= f.legendRows.size() * (lhLegend + 1) + pad;
            f.legendTop = height - pad - f.legendRows.size() * (lhLegend + 1);
            f.legendLeft = pad;
        }
    }
    if (right - left < kMinArea || bottom - top < kMinArea) {
        char size[64];
        std::snprintf(size, sizeof size, "%.0f x %.0f pt", width, height);
        failInput(s.name, "", std::string("figure ") + size + " is too small for its labels");
    }
    f.area.left = left, f.area.top = top, f.area.right = right, f.area.bottom = bottom;
    return f;
}

void drawLegendSample(Figure& fig, const LegendEntry& e, double x, double y) {
    const double mid = y + figureLineHeight(st().legendSize) / 2;
    if (e.kind == LegendEntry::Swatch) {
        fig.fillRect({x, mid - 3, x + kSwatch, mid + 3}, e.colour);
        return;
    }
    if (e.band) fig.fillRect({x, mid - 3, x + kSwatch, mid + 3}, e.colour, 0.22);
    fig.polyline({{x, mid}, {x + kSwatch, mid}}, e.colour, st().seriesWidth, e.dash);
    if (e.markers) fig.circle({x + kSwatch / 2, mid}, st().markerRadius, e.colour, true);
}

void drawFrame(Figure& fig, const FrameSpec& s, const Frame& f) {
    const double pad = st().pad;
    const PlotArea& a = f.area;
    double y = pad;
    for (const std::string& line : f.titleLines) {
        const double w = figureTextWidth(line, st().titleSize);
        const double x = std::clamp((a.left + a.right - w) / 2, pad, fig.width() - pad - w);
        y = fig.text(line, x, y, st().titleSize, TextRole::Title).y1;
    }
    const double lhLabel = figureLineHeight(st().labelSize);
    if (!s.xLabel.empty()) {
        const std::string label = shortened(s.xLabel, st().labelSize, fig.width() - 2 * pad);
        const double w = figureTextWidth(label, st().labelSize);
        const double x = std::clamp((a.left + a.right - w) / 2, pad, fig.width() - pad - w);
        fig.text(label, x, a.bottom + kTickLen + s.xBlock + 2, st().labelSize, TextRole::AxisTitle);
    }
    if (!s.yLabel.empty()) {
        const std::string label = shortened(s.yLabel, st().labelSize, a.bottom - a.top + lhLabel);
        const double len = figureTextWidth(label, st().labelSize);
        const double y0 = std::clamp((a.top + a.bottom - len) / 2, pad, fig.height() - pad - len);
        fig.text(label, pad, y0, st().labelSize, TextRole::AxisTitle, kBlack, true);
    }
    if (s.legend.empty()) return;
    const double rowH = figureLineHeight(st().legendSize) + 1;
    Box box{1e9, 1e9, -1e9, -1e9};
    auto entry = [&](const LegendEntry& e, double x, double yy) {
        drawLegendSample(fig, e, x, yy);
        const Box t = fig.text(e.name, x + kSwatch + kSwatchGap, yy, st().legendSize, TextRole::Legend);
        box = {std::min(box.x0, x), std::min(box.y0, t.y0), std::max(box.x1, t.x1), std::max(box.y1, t.y1)};
    };
    if (f.legendRight) {
        for (size_t i = 0; i < s.legend.size(); ++i) entry(s.legend[i], f.legendLeft, f.legendTop + i * rowH);
    } else {
        for (size_t r = 0; r < f.legendRows.size(); ++r) {
            double x = f.legendLeft;
            for (size_t i : f.legendRows[r]) {
                entry(s.legend[i], x, f.legendTop + r * rowH);
                x += entryWidth(s.legend[i]) + kLegendGap;
            }
        }
    }
    fig.legends.push_back(box);
}

// Horizontal grid, the left axis with its ticks and labels, the bottom axis line.
void drawYAxis(Figure& fig, const PlotArea& a, const Axis& y) {
    const double lh = figureLineHeight(st().tickSize);
    for (double v : ticksOf(y)) {
        const double py = a.yAt(v);
        if (py > a.top + 0.5 && py < a.bottom - 0.5) fig.polyline({{a.left, py}, {a.right, py}}, st().grid, st().gridWidth);
        fig.polyline({{a.left - kTickLen, py}, {a.left, py}}, st().axis, st().axisWidth);
        const std::string s = tickLabel(v, y.step);
        fig.text(s, a.left - kTickLen - 2 - figureTextWidth(s, st().tickSize), py - lh / 2, st().tickSize, TextRole::Tick);
    }
    fig.polyline({{a.left, a.top}, {a.left, a.bottom}}, st().axis, st().axisWidth);
    fig.polyline({{a.left, a.bottom}, {a.right, a.bottom}}, st().axis, st().axisWidth);
}

// ---- category labels (bar groups, box names) ------------------------------------------------

struct Categories {
    double size = 7;
    std::vector<std::vector<std::string>> lines;  // per category
    bool staggered = false;  // odd categories a row block lower, so each label has two slots
    double rowBlock = 0;     // height of one block of lines
    double height = 0;
};
// Wrapped at spaces to the slot, then one point smaller, then staggered; shortened only when
// nothing else fits.
Categories fitCategories(const std::vector<std::string>& names, double slot) {
    Categories c;
    for (bool stagger : {false, true})
        for (double size : {st().tickSize, st().tickSize - 1}) {
            c.size = size;
            c.staggered = stagger && names.size() > 1;
            c.lines.clear();
            bool fits = true;
            size_t most = 1;
            for (const auto& n : names) {
                c.lines.push_back(wrapped(n, size, (c.staggered ? 2 * slot : slot) - 2));
                most = std::max(most, c.lines.back().size());
                for (const auto& l : c.lines.back()) fits = fits && l.find(kEllipsis) == std::string::npos;
            }
            c.rowBlock = most * figureLineHeight(size);
            c.height = c.rowBlock * (c.staggered ? 2 : 1) + 2;
            if (fits) return c;
        }
    return c;
}
void drawCategories(Figure& fig, const PlotArea& a, const Categories& c) {
    const double slot = (a.right - a.left) / c.lines.size();
    for (size_t i = 0; i < c.lines.size(); ++i) {
        const double cx = a.left + slot * (i + 0.5);
        const double drop = c.staggered && i % 2 ? c.rowBlock : 0;
        fig.polyline({{cx, a.bottom}, {cx, a.bottom + kTickLen + drop}}, st().axis, st().axisWidth);
        double y = a.bottom + kTickLen + 1 + drop;
        for (const auto& line : c.lines[i]) {
            const double w = figureTextWidth(line, c.size);
            y = fig.text(line, std::clamp(cx - w / 2, st().pad, fig.width() - st().pad - w), y, c.size, TextRole::Category).y1;
        }
    }
}

// Runs a layout twice: once to learn the data rectangle's height (which sets how many y ticks
// fit), once with those ticks.
template <class Measure>
Frame settle(FrameSpec& spec, const YSpec& ys, double width, double height, Axis& y, Measure&& measure) {
    y = yAxisFor(ys, height / 2, spec.name);
    Frame f;
    for (int pass = 0; pass < 2; ++pass) {
        spec.yTicks.clear();
        for (double v : ticksOf(y)) spec.yTicks.push_back(tickLabel(v, y.step));
        measure(spec, f, pass);
        f = layoutFrame(spec, width, height);
        y = yAxisFor(ys, f.area.bottom - f.area.top, spec.name);
    }
    spec.yTicks.clear();
    for (double v : ticksOf(y)) spec.yTicks.push_back(tickLabel(v, y.step));
    measure(spec, f, 2);
    f = layoutFrame(spec, width, height);
    f.area.yMin = y.lo, f.area.yMax = y.hi;
    return f;
}

// The chart's canvas, its size checked before any layout.
Figure blankFigure(FigureSize size, const std::string& name) {
    try {
        return Figure(size.width, size.height);
    } catch (const InputError& e) {
        failInput(name, "", e.what());
    }
}

double quantileSorted(const std::vector<double>& s, double q) {
    if (s.empty()) return std::nan("");
    const double pos = q * (s.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const double frac = pos - i;
    return i + 1 < s.size() ? s[i] + frac * (s[i + 1] - s[i]) : s[i];
}

}  // namespace

double PlotArea::xAt(double x) const { return left + (x - xMin) / (xMax - xMin) * (right - left); }
double PlotArea::yAt(double y) const { return bottom - (y - yMin) / (yMax - yMin) * (bottom - top); }

// ---- bar chart ------------------------------------------------------------------------------

Figure drawBarChart(const BarChart& chart, FigureSize size, ChartLayout* layout) {
    const std::string name = chartName("bar chart", chart.title);
    Figure fig = blankFigure(size, name);
    const size_t S = chart.series.size(), G = chart.groups.size();
    if (S == 0 || G == 0) failInput(name, "", "needs at least one series and one group");
    if (static_cast<double>(S) * G > 100000) failInput(name, "", "too many bars");
    auto checkShape = [&](const std::vector<std::vector<double>>& v, const char* what, bool optional) {
        if (optional && v.empty()) return;
        if (v.size() != S) failInput(name, what, std::to_string(v.size()) + " rows for " + std::to_string(S) + " series");
        for (size_t s = 0; s < S; ++s)
            if (v[s].size() != G)
                failInput(name, std::string(what) + " of '" + chart.series[s] + "'",
                          std::to_string(v[s].size()) + " values for " + std::to_string(G) + " groups");
    };
    checkShape(chart.values, "values", false);
    checkShape(chart.errorLow, "errorLow", true);
    checkShape(chart.errorHigh, "errorHigh", true);
    const bool errors = !chart.errorLow.empty() && !chart.errorHigh.empty();

    double lo = 0, hi = 0;
    bool any = false;
    for (size_t s = 0; s < S; ++s)
        for (size_t g = 0; g < G; ++g)
            for (double v : {chart.values[s][g], errors ? chart.errorLow[s][g] : chart.values[s][g],
                             errors ? chart.errorHigh[s][g] : chart.values[s][g]})
                if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v), any = true;
    if (!any) failInput(name, "", "no finite value to draw");

    FrameSpec spec;
    spec.name = name, spec.title = chart.title, spec.xLabel = chart.xLabel, spec.yLabel = chart.yLabel;
    for (size_t s = 0; s < S; ++s) spec.legend.push_back({chart.series[s], colourOf(chart.series[s], chart.colours)});
    if (S == 1 && G > 1) spec.legend.clear();  // one series: its colour says nothing the axis does not
    Categories cats;
    Axis y{};
    Frame f = settle(spec, {lo, hi, chart.yMin, chart.yMax, true}, size.width, size.height, y,
                     [&](FrameSpec& sp, const Frame& prev, int pass) {
                         const double slot = pass == 0 ? (size.width * 0.6) / G : (prev.area.right - prev.area.left) / G;
                         cats = fitCategories(chart.groups, slot);
                         sp.xBlock = cats.height;
                     });
    PlotArea& a = f.area;
    a.xMin = 0, a.xMax = static_cast<double>(G);

    drawYAxis(fig, a, y);
    ChartLayout out;
    out.bars.assign(S, std::vector<Box>(G));
    const double slot = (a.right - a.left) / G;
    const double inner = slot * 0.8, barW = inner / S;
    const double base = std::clamp(0.0, y.lo, y.hi);
    fig.dataPoints.assign(S, {});
    for (size_t g = 0; g < G; ++g)
        for (size_t s = 0; s < S; ++s) {
            const double v = chart.values[s][g];
            const double x0 = a.left + slot * g + (slot - inner) / 2 + barW * s;
            const double x1 = x0 + barW - (S > 1 ? std::min(0.5, barW * 0.1) : 0);
            Box r{x0, base, x1, base};
            if (std::isfinite(v)) {
                const double vc = std::clamp(v, y.lo, y.hi);
                r.y0 = a.yAt(std::max(vc, base));
                r.y1 = a.yAt(std::min(vc, base));
                fig.fillRect(r, spec.legend.empty() ? colourOf(chart.series[s], chart.colours) : spec.legend[s].colour);
                fig.dataPoints[s].push_back({(x0 + x1) / 2, a.yAt(vc)});
            }
            out.bars[s][g] = r;
            if (errors && std::isfinite(chart.errorLow[s][g]) && std::isfinite(chart.errorHigh[s][g])) {
                const double cx = (x0 + x1) / 2;
                const double yl = a.yAt(std::clamp(chart.errorLow[s][g], y.lo, y.hi));
                const double yh = a.yAt(std::clamp(chart.errorHigh[s][g], y.lo, y.hi));
                const double cap = std::max(1.0, (x1 - x0) / 4.0);
                fig.polyline({{cx, yl}, {cx, yh}}, kBlack, st().axisWidth);
                fig.polyline({{cx - cap, yl}, {cx + cap, yl}}, kBlack, st().axisWidth);
                fig.polyline({{cx - cap, yh}, {cx + cap, yh}}, kBlack, st().axisWidth);
                fig.dataPoints[s].push_back({cx, yl});
                fig.dataPoints[s].push_back({cx, yh});
            }
        }
    drawCategories(fig, a, cats);
    drawFrame(fig, spec, f);
    out.area = a;
    if (layout) *layout = out;
    return fig;
}

// ---- line chart -----------------------------------------------------------------------------

namespace {

struct DataRange {
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
};

// Checks each series' sizes and returns the range of the finite data, bands and reference
// lines included.
DataRange lineChartRange(const LineChart& chart, const std::string& name) {
    long total = 0;
    DataRange r;
    bool any = false;
    for (const LineSeries& s : chart.series) {
        const std::string where = "series '" + s.name + "'";
        if (s.x.empty()) failInput(name, where, "is empty");
        if (s.y.size() != s.x.size())
            failInput(name, where, std::to_string(s.x.size()) + " x values, " + std::to_string(s.y.size()) + " y values");
        const bool band = !s.bandLow.empty() || !s.bandHigh.empty();
        if (band && (s.bandLow.size() != s.x.size() || s.bandHigh.size() != s.x.size()))
            failInput(name, where, "band needs as many low and high values as x values");
        total += static_cast<long>(s.x.size());
        if (total > kMaxItems) failInput(name, where, "too many points");
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i])) continue;
            for (double v : {s.y[i], band ? s.bandLow[i] : NAN, band ? s.bandHigh[i] : NAN})
                if (std::isfinite(v)) {
                    r.ylo = std::min(r.ylo, v), r.yhi = std::max(r.yhi, v), any = true;
                    r.xlo = std::min(r.xlo, s.x[i]), r.xhi = std::max(r.xhi, s.x[i]);
                }
        }
    }
    if (!any) failInput(name, "", "no finite value to draw");
    for (const MarkerLine& m : chart.horizontalLines)
        if (std::isfinite(m.at)) r.ylo = std::min(r.ylo, m.at), r.yhi = std::max(r.yhi, m.at);
    return r;
}

bool inside(const MarkerLine& m, double lo, double hi) { return std::isfinite(m.at) && m.at >= lo && m.at <= hi; }

// x ticks for a data width: as many as fit with their labels a gap apart.
Axis xAxisFor(const LineChart& chart, const DataRange& r, double plotWidth, const std::string& name) {
    Axis x{};
    for (int target = 8; target >= 2; --target) {
        x = limitAxis(niceAxis(r.xlo, r.xhi, target, false), chart.xMin, chart.xMax, target, name, "xMax must be above xMin");
        const std::vector<double> t = ticksOf(x);
        double widest = 0;
        for (double v : t) widest = std::max(widest, figureTextWidth(tickLabel(v, x.step), st().tickSize));
        const double spacing = t.size() > 1 ? plotWidth * x.step / (x.hi - x.lo) : 1e9;
        if (spacing >= widest + 6) break;
    }
    return x;
}

// Vertical marker labels above the data: each centred on its line within the data's width,
// moved to a further row while it would touch a label already placed.
struct MarkerLabel {
    std::string text;
    double x;
    int row;
};
std::vector<MarkerLabel> placeMarkerLabels(const LineChart& chart, const PlotArea& a, const Axis& x) {
    std::vector<MarkerLabel> out;
    std::vector<std::vector<std::pair<double, double>>> rows;
    for (const MarkerLine& m : chart.verticalMarkers) {
        if (!inside(m, x.lo, x.hi) || m.label.empty()) continue;
        const std::string text = shortened(m.label, st().tickSize, a.right - a.left);
        const double w = figureTextWidth(text, st().tickSize);
        const double x0 = std::clamp(a.xAt(m.at) - w / 2, a.left, a.right - w);
        int row = 0;
        for (;; ++row) {
            if (row == int(rows.size())) rows.emplace_back();
            bool clash = false;
            for (auto [l, r] : rows[size_t(row)]) clash = clash || (x0 < r + 3 && l < x0 + w + 3);
            if (!clash) break;
        }
        rows[size_t(row)].push_back({x0, x0 + w});
        out.push_back({text, x0, row});
    }
    return out;
}

}  // namespace

Figure drawLineChart(const LineChart& chart, FigureSize size, ChartLayout* layout) {
    const std::string name = chartName("line chart", chart.title);
    Figure fig = blankFigure(size, name);
    if (chart.series.empty()) failInput(name, "", "needs at least one series");
    const DataRange r = lineChartRange(chart, name);
    const double pad = 0.05 * (r.yhi - r.ylo);

    FrameSpec spec;
    spec.name = name, spec.title = chart.title, spec.xLabel = chart.xLabel, spec.yLabel = chart.yLabel;
    std::vector<Rgb> colours;
    for (const LineSeries& s : chart.series) {
        colours.push_back(colourOf(s.name, chart.colours));
        const bool few = !s.reference && std::count_if(s.y.begin(), s.y.end(), [](double v) { return std::isfinite(v); }) < 4;
        spec.legend.push_back({s.name, colours.back(), LegendEntry::Line, s.dashed ? st().dash : 0, !s.bandLow.empty(), few});
    }
    for (const MarkerLine& m : chart.horizontalLines)
        if (!m.label.empty() && std::isfinite(m.at))
            spec.legend.push_back({m.label, m.colour, LegendEntry::Line, m.dotted ? st().dot : st().dash});
    Axis x{}, y{};
    std::vector<MarkerLabel> markerLabels;
    Frame f = settle(spec, {r.ylo - pad, r.yhi + pad, chart.yMin, chart.yMax, true}, size.width, size.height, y,
                     [&](FrameSpec& sp, const Frame& prev, int pass) {
                         PlotArea guess = prev.area;
                         if (pass == 0) guess = {size.width * 0.15, 0, size.width * 0.75, 1};
                         x = xAxisFor(chart, r, guess.right - guess.left, name);
                         guess.xMin = x.lo, guess.xMax = x.hi;
                         markerLabels = placeMarkerLabels(chart, guess, x);
                         sp.markerRows = 0;
                         for (const auto& m : markerLabels) sp.markerRows = std::max(sp.markerRows, m.row + 1);
                         const std::vector<double> t = ticksOf(x);
                         sp.xBlock = figureLineHeight(st().tickSize) / 2 + 1 + figureLineHeight(st().tickSize);
                         sp.rightOverhang = t.empty() ? 0 : std::max(0.0, figureTextWidth(tickLabel(t.back(), x.step), st().tickSize) / 2 -
                                                                             (guess.right - guess.left) * (x.hi - t.back()) / (x.hi - x.lo));
                     });
    PlotArea& a = f.area;
    a.xMin = x.lo, a.xMax = x.hi;
    markerLabels = placeMarkerLabels(chart, a, x);

    drawYAxis(fig, a, y);
    // x grid, ticks and labels.
    const double lhTick = figureLineHeight(st().tickSize);
    for (double v : ticksOf(x)) {
        const double px = a.xAt(v);
        if (px > a.left + 0.5 && px < a.right - 0.5) fig.polyline({{px, a.top}, {px, a.bottom}}, st().grid, st().gridWidth);
        fig.polyline({{px, a.bottom}, {px, a.bottom + kTickLen}}, st().axis, st().axisWidth);
        const std::string s = tickLabel(v, x.step);
        const double w = figureTextWidth(s, st().tickSize);
        fig.text(s, std::clamp(px - w / 2, st().pad, size.width - st().pad - w), a.bottom + lhTick / 2 + 1,
                 st().tickSize, TextRole::Tick);
    }
    fig.clip(a.box());
    // Bands first, all of them, so no band hides another series' line.
    for (size_t k = 0; k < chart.series.size(); ++k) {
        const LineSeries& s = chart.series[k];
        if (s.bandLow.empty()) continue;
        std::vector<Point> upper, lower;
        auto flush = [&] {
            if (upper.size() >= 2) {
                std::vector<Point> poly = upper;
                poly.insert(poly.end(), lower.rbegin(), lower.rend());
                fig.fillPolygon(poly, colours[k], 0.22);
            }
            upper.clear(), lower.clear();
        };
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.bandLow[i]) || !std::isfinite(s.bandHigh[i])) {
                flush();
                continue;
            }
            upper.push_back({a.xAt(s.x[i]), a.yAt(s.bandHigh[i])});
            lower.push_back({a.xAt(s.x[i]), a.yAt(s.bandLow[i])});
        }
        flush();
    }
    for (const MarkerLine& m : chart.horizontalLines)
        if (inside(m, y.lo, y.hi))
            fig.polyline({{a.left, a.yAt(m.at)}, {a.right, a.yAt(m.at)}}, m.colour, st().axisWidth, m.dotted ? st().dot : st().dash);
    fig.dataPoints.assign(chart.series.size(), {});
    for (size_t k = 0; k < chart.series.size(); ++k) {
        const LineSeries& s = chart.series[k];
        std::vector<Point> run;
        auto flush = [&] {
            fig.polyline(run, colours[k], st().seriesWidth, s.dashed ? st().dash : 0);
            run.clear();
        };
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
                flush();
                continue;
            }
            const Point p{a.xAt(s.x[i]), a.yAt(s.y[i])};
            run.push_back(p);
            if (a.box().contains(p)) fig.dataPoints[k].push_back(p);
        }
        flush();
    }
    for (const MarkerLine& m : chart.verticalMarkers)
        if (inside(m, x.lo, x.hi)) fig.polyline({{a.xAt(m.at), a.top}, {a.xAt(m.at), a.bottom}}, kBlack, st().axisWidth, st().dash);
    fig.unclip();
    // Markers unclipped: a point on the data's edge shows whole.
    for (size_t k = 0; k < chart.series.size(); ++k)
        if (spec.legend[k].markers)
            for (const Point& p : fig.dataPoints[k]) fig.circle(p, st().markerRadius, colours[k], true);
    for (const MarkerLabel& m : markerLabels)
        fig.text(m.text, m.x, a.top - lhTick / 2 - (spec.markerRows - m.row) * (lhTick + 1), st().tickSize, TextRole::Label);
    drawFrame(fig, spec, f);
    if (layout) *layout = ChartLayout{a, {}};
    return fig;
}

// ---- box plot -------------------------------------------------------------------------------

BoxSummary boxSummary(std::vector<double> samples) {
    std::erase_if(samples, [](double v) { return !std::isfinite(v); });
    std::sort(samples.begin(), samples.end());
    BoxSummary b;
    b.count = static_cast<long>(samples.size());
    if (samples.empty()) {
        b.q1 = b.median = b.q3 = b.whiskerLow = b.whiskerHigh = std::nan("");
        return b;
    }
    b.q1 = quantileSorted(samples, 0.25);
    b.median = quantileSorted(samples, 0.5);
    b.q3 = quantileSorted(samples, 0.75);
    const double iqr = b.q3 - b.q1, lo = b.q1 - 1.5 * iqr, hi = b.q3 + 1.5 * iqr;
    b.whiskerLow = b.q1, b.whiskerHigh = b.q3;
    for (double v : samples) {
        if (v < lo || v > hi) b.outliers.push_back(v);
        else b.whiskerLow = std::min(b.whiskerLow, v), b.whiskerHigh = std::max(b.whiskerHigh, v);
    }
    return b;
}

Figure drawBoxPlot(const BoxPlot& chart, FigureSize size, ChartLayout* layout) {
    const std::string name = chartName("box plot", chart.title);
    Figure fig = blankFigure(size, name);
    const size_t B = chart.names.size();
    if (B == 0) failInput(name, "", "needs at least one box");
    if (chart.samples.size() != B)
        failInput(name, "", std::to_string(chart.samples.size()) + " sample sets for " + std::to_string(B) + " names");
    long total = 0;
    std::vector<BoxSummary> boxes;
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& s : chart.samples) {
        total += static_cast<long>(s.size());
        if (total > kMaxItems) failInput(name, "", "too many samples");
        boxes.push_back(boxSummary(s));
        for (double v : s)
            if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (!std::isfinite(lo)) failInput(name, "", "no finite value to draw");
    const double pad = 0.05 * (hi - lo);

    FrameSpec spec;
    spec.name = name, spec.title = chart.title, spec.xLabel = chart.xLabel, spec.yLabel = chart.yLabel;
    Categories cats;
    Axis y{};
    Frame f = settle(spec, {lo - pad, hi + pad, chart.yMin, chart.yMax, true}, size.width, size.height, y,
                     [&](FrameSpec& sp, const Frame& prev, int pass) {
                         const double slot = pass == 0 ? (size.width * 0.8) / B : (prev.area.right - prev.area.left) / B;
                         cats = fitCategories(chart.names, slot);
                         sp.xBlock = cats.height;
                     });
    PlotArea& a = f.area;
    a.xMin = 0, a.xMax = static_cast<double>(B);

    drawYAxis(fig, a, y);
    ChartLayout out;
    out.bars.assign(1, std::vector<Box>(B));
    fig.dataPoints.assign(B, {});
    const double slot = (a.right - a.left) / B;
    const double w = st().seriesWidth;
    auto py = [&](double v) { return a.yAt(std::clamp(v, y.lo, y.hi)); };
    for (size_t i = 0; i < B; ++i) {
        const BoxSummary& b = boxes[i];
        if (b.count == 0) continue;
        const Rgb col = colourOf(chart.names[i], chart.colours);
        const double cx = a.left + slot * (i + 0.5);
        const double half = std::min(slot * 0.3, 20.0);
        // Whiskers behind the box.
        fig.polyline({{cx, py(b.whiskerLow)}, {cx, py(b.q1)}}, col, w);
        fig.polyline({{cx, py(b.q3)}, {cx, py(b.whiskerHigh)}}, col, w);
        fig.polyline({{cx - half / 2, py(b.whiskerLow)}, {cx + half / 2, py(b.whiskerLow)}}, col, w);
        fig.polyline({{cx - half / 2, py(b.whiskerHigh)}, {cx + half / 2, py(b.whiskerHigh)}}, col, w);
        const Box r{cx - half, py(b.q3), cx + half, py(b.q1)};
        fig.fillRect(r, lighten(col, 0.55));
        fig.strokeRect(r, col, w);
        fig.polyline({{r.x0, py(b.median)}, {r.x1, py(b.median)}}, kBlack, 1.2);
        for (double v : b.outliers)
            if (v >= y.lo && v <= y.hi) fig.circle({cx, py(v)}, st().markerRadius, col, false);
        out.bars[0][i] = r;
        fig.dataPoints[i] = {{cx, py(b.whiskerLow)}, {cx, py(b.whiskerHigh)}};
    }
    drawCategories(fig, a, cats);
    drawFrame(fig, spec, f);
    out.area = a;
    if (layout) *layout = out;
    return fig;
}

}  // namespace headmotion
