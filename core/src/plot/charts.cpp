// Bar, line and box charts drawn on a Canvas: axes with "nice" ticks, a legend to the right of
// the data, labels in the built-in font. Layout is computed, never guessed, so labels do not
// overlap the data at the default sizes.
#include "headmotion/plot.h"

#include "headmotion/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace headmotion {
namespace {

constexpr int kText = 2;   // scale of tick labels, axis labels and legend
constexpr int kTitle = 3;  // scale of the title
constexpr int kPad = 12;
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kAxis{60, 60, 60};
constexpr long kMaxItems = 10'000'000;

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

double niceStep(double range, int target) {
    if (!(range > 0) || !std::isfinite(range)) return 1;
    const double raw = range / target;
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

// The axis with the chart's own limits where they are finite, its step recomputed for them;
// refuses limits that leave nothing (`message`, e.g. "yMax must be above yMin").
Axis limitAxis(Axis axis, double min, double max, int target, const std::string& name, const char* message) {
    if (std::isfinite(min)) axis.lo = min;
    if (std::isfinite(max)) axis.hi = max;
    if (!(axis.hi > axis.lo)) failInput(name, "", message);
    axis.step = niceStep(axis.hi - axis.lo, target);
    return axis;
}

std::vector<std::string> tickLabels(const Axis& a) {
    std::vector<std::string> labels;
    for (double v : ticksOf(a)) labels.push_back(tickLabel(v, a.step));
    return labels;
}

// Margins and the legend for one chart; the data rectangle is what is left.
struct Frame {
    PlotArea area;
    int legendX = 0;
    bool legend = false;
};

Frame layoutFrame(int width, int height, const std::string& title, const std::string& xLabel,
                  const std::string& yLabel, const std::vector<std::string>& yTickLabels,
                  const std::vector<std::string>& legendNames, int xTickRows) {
    Frame f;
    int top = kPad + (title.empty() ? 0 : Canvas::textHeight(kTitle) + kPad);
    int maxTick = 0;
    for (const auto& s : yTickLabels) maxTick = std::max(maxTick, Canvas::textWidth(s, kText));
    int left = kPad + (yLabel.empty() ? 0 : Canvas::textHeight(kText) + 10) + maxTick + 10;
    int right = width - kPad;
    if (!legendNames.empty()) {
        int maxName = 0;
        for (const auto& s : legendNames) maxName = std::max(maxName, Canvas::textWidth(s, kText));
        const int legendW = 16 + 22 + 8 + maxName;
        if (right - legendW - left > width / 3) {  // only if the data keeps most of the room
            right -= legendW;
            f.legendX = right + 16;
            f.legend = true;
        }
    }
    int bottom = height - kPad - xTickRows * (Canvas::textHeight(kText) + 4) - 8 -
                 (xLabel.empty() ? 0 : Canvas::textHeight(kText) + 8);
    if (right - left < 20 || bottom - top < 20)
        failInput("chart", "", "canvas " + std::to_string(width) + "x" + std::to_string(height) +
                                   " is too small for the labels");
    f.area.left = left, f.area.top = top, f.area.right = right, f.area.bottom = bottom;
    return f;
}

void drawTitleAndLabels(Canvas& c, const Frame& f, const std::string& title, const std::string& xLabel,
                        const std::string& yLabel) {
    const PlotArea& a = f.area;
    if (!title.empty()) {
        const int w = Canvas::textWidth(title, kTitle);
        c.text(std::max(kPad, (a.left + a.right - w) / 2), kPad, title, kBlack, kTitle);
    }
    if (!xLabel.empty()) {
        const int w = Canvas::textWidth(xLabel, kText);
        c.text((a.left + a.right - w) / 2, c.height() - kPad - Canvas::textHeight(kText), xLabel, kBlack, kText);
    }
    if (!yLabel.empty()) {
        const int len = Canvas::textWidth(yLabel, kText);
        c.textVertical(kPad, std::max(a.top, (a.top + a.bottom - len) / 2), yLabel, kBlack, kText);
    }
}

// Horizontal grid, left axis with ticks and labels, bottom axis line.
void drawYAxis(Canvas& c, const PlotArea& a, const Axis& y) {
    const int glyphH = 7 * kText;  // cap height: centre numbers on it, not on the descenders
    for (double v : ticksOf(y)) {
        const int py = static_cast<int>(std::lround(a.yPixel(v)));
        if (py > a.top && py < a.bottom) c.fillRect(a.left, py, a.right, py + 1, kGrid);
        c.fillRect(a.left - 6, py, a.left - 1, py + 1, kAxis);
        const std::string s = tickLabel(v, y.step);
        c.text(a.left - 10 - Canvas::textWidth(s, kText), py - glyphH / 2, s, kBlack, kText);
    }
    c.fillRect(a.left - 1, a.top, a.left, a.bottom + 1, kAxis);
    c.fillRect(a.left - 1, a.bottom, a.right, a.bottom + 1, kAxis);
}

// Legend entries: a filled swatch (bars), or a line sample, dashed and over a band as drawn.
struct LegendStyle {
    bool line = false, dashed = false, band = false;
};
void drawLegend(Canvas& c, const Frame& f, const std::vector<std::string>& names, const std::vector<Rgb>& colours,
                const std::vector<LegendStyle>& styles) {
    if (!f.legend) return;
    int y = f.area.top + 4;
    const int rowH = Canvas::textHeight(kText) + 10;
    for (size_t i = 0; i < names.size(); ++i, y += rowH) {
        if (y + rowH > c.height()) break;
        const int mid = y + 7 * kText / 2;
        const LegendStyle st = i < styles.size() ? styles[i] : LegendStyle{};
        if (st.line) {
            if (st.band) c.blendRect(f.legendX, mid - 7, f.legendX + 22, mid + 8, colours[i], 0.22);
            c.line(f.legendX, mid, f.legendX + 22, mid, colours[i], 3, st.dashed ? 5 : 0);
        } else
            c.fillRect(f.legendX, mid - 7, f.legendX + 22, mid + 8, colours[i]);
        c.text(f.legendX + 30, y, names[i], kBlack, kText);
    }
}

// Category labels centred under slots; smaller, then staggered, when they do not fit.
struct CategoryLabels {
    int scale = kText;
    int rows = 1;
};
CategoryLabels fitCategories(const std::vector<std::string>& names, double slot) {
    int maxW2 = 0, maxW1 = 0;
    for (const auto& s : names) {
        maxW2 = std::max(maxW2, Canvas::textWidth(s, 2));
        maxW1 = std::max(maxW1, Canvas::textWidth(s, 1));
    }
    if (maxW2 <= slot - 6) return {2, 1};
    if (maxW2 <= 2 * slot - 6) return {2, 2};
    if (maxW1 <= slot - 4) return {1, 1};
    return {1, 2};
}
void drawCategories(Canvas& c, const PlotArea& a, const std::vector<std::string>& names, const CategoryLabels& fit) {
    const double slot = double(a.right - a.left) / names.size();
    for (size_t i = 0; i < names.size(); ++i) {
        const int w = Canvas::textWidth(names[i], fit.scale);
        const int cx = static_cast<int>(a.left + slot * (i + 0.5));
        const int row = fit.rows == 2 ? static_cast<int>(i % 2) : 0;
        const int y = a.bottom + 8 + row * (Canvas::textHeight(kText) + 4);
        c.fillRect(cx, a.bottom, cx + 1, a.bottom + 5 + row * (Canvas::textHeight(kText) + 4), kAxis);
        c.text(cx - w / 2, y, names[i], kBlack, fit.scale);
    }
}

// Liang–Barsky: clips the segment to the data rectangle; false when nothing is left.
bool clipSegment(const PlotArea& a, double& x0, double& y0, double& x1, double& y1) {
    const double xmin = a.left, xmax = a.right - 1, ymin = a.top, ymax = a.bottom - 1;
    double t0 = 0, t1 = 1;
    const double dx = x1 - x0, dy = y1 - y0;
    const double p[4] = {-dx, dx, -dy, dy}, q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0) {
            if (q[i] < 0) return false;
        } else {
            const double t = q[i] / p[i];
            if (p[i] < 0) t0 = std::max(t0, t);
            else t1 = std::min(t1, t);
        }
    }
    if (t0 > t1) return false;
    const double nx0 = x0 + t0 * dx, ny0 = y0 + t0 * dy, nx1 = x0 + t1 * dx, ny1 = y0 + t1 * dy;
    x0 = nx0, y0 = ny0, x1 = nx1, y1 = ny1;
    return true;
}

double quantileSorted(const std::vector<double>& s, double q) {
    if (s.empty()) return std::nan("");
    const double pos = q * (s.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const double frac = pos - i;
    return i + 1 < s.size() ? s[i] + frac * (s[i + 1] - s[i]) : s[i];
}

}  // namespace

double PlotArea::xPixel(double x) const { return left + (x - xMin) / (xMax - xMin) * (right - left); }
double PlotArea::yPixel(double y) const { return bottom - (y - yMin) / (yMax - yMin) * (bottom - top); }

// ---- bar chart ------------------------------------------------------------------------------

Canvas drawBarChart(const BarChart& chart, int width, int height, ChartLayout* layout) {
    const std::string name = chartName("bar chart", chart.title);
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
    if (!any) hi = 1;
    const Axis y = limitAxis(niceAxis(lo, hi, 6, true), chart.yMin, chart.yMax, 6, name, "yMax must be above yMin");

    const std::vector<std::string> yTicks = tickLabels(y);
    // Category fit needs the slot width, which depends on the left margin only.
    Frame probe = layoutFrame(width, height, chart.title, chart.xLabel, chart.yLabel, yTicks, chart.series, 1);
    const CategoryLabels fit =
        fitCategories(chart.groups, double(probe.area.right - probe.area.left) / G);
    Frame f = layoutFrame(width, height, chart.title, chart.xLabel, chart.yLabel, yTicks, chart.series, fit.rows);
    PlotArea& a = f.area;
    a.xMin = 0, a.xMax = static_cast<double>(G), a.yMin = y.lo, a.yMax = y.hi;

    Canvas c(width, height);
    drawYAxis(c, a, y);
    std::vector<Rgb> colours;
    for (const auto& s : chart.series) colours.push_back(colourOf(s, chart.colours));

    ChartLayout out;
    out.bars.assign(S, std::vector<PixelRect>(G));
    const double slot = double(a.right - a.left) / G;
    const double inner = slot * 0.8, barW = inner / S;
    const double base = std::clamp(0.0, y.lo, y.hi);
    for (size_t g = 0; g < G; ++g)
        for (size_t s = 0; s < S; ++s) {
            const double v = chart.values[s][g];
            const int x0 = static_cast<int>(std::lround(a.left + slot * g + (slot - inner) / 2 + barW * s));
            const int x1 = std::max(x0 + 1, static_cast<int>(std::lround(a.left + slot * g + (slot - inner) / 2 + barW * (s + 1))) - (S > 1 ? 1 : 0));
            PixelRect r{x0, 0, x1, 0};
            if (std::isfinite(v)) {
                const double vc = std::clamp(v, y.lo, y.hi);
                r.y0 = static_cast<int>(std::lround(a.yPixel(std::max(vc, base))));
                r.y1 = static_cast<int>(std::lround(a.yPixel(std::min(vc, base))));
                c.fillRect(r.x0, r.y0, r.x1, r.y1, colours[s]);
            }
            out.bars[s][g] = r;
            if (errors && std::isfinite(chart.errorLow[s][g]) && std::isfinite(chart.errorHigh[s][g])) {
                const double cx = (x0 + x1 - 1) / 2.0;
                const double yl = a.yPixel(std::clamp(chart.errorLow[s][g], y.lo, y.hi));
                const double yh = a.yPixel(std::clamp(chart.errorHigh[s][g], y.lo, y.hi));
                const double cap = std::max(2.0, (x1 - x0) / 4.0);
                c.line(cx, yl, cx, yh, kBlack, 2);
                c.line(cx - cap, yl, cx + cap, yl, kBlack, 2);
                c.line(cx - cap, yh, cx + cap, yh, kBlack, 2);
            }
        }
    drawCategories(c, a, chart.groups, fit);
    drawTitleAndLabels(c, f, chart.title, chart.xLabel, chart.yLabel);
    drawLegend(c, f, chart.series, colours, {});
    out.area = a;
    if (layout) *layout = out;
    return c;
}

// ---- line chart -----------------------------------------------------------------------------

namespace {

struct DataRange {
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
};

// Checks each series' sizes and returns the range of the finite data, bands and reference
// lines included ([0, 1] on an axis without any).
DataRange lineChartRange(const LineChart& chart, const std::string& name) {
    long total = 0;
    DataRange r;
    for (const LineSeries& s : chart.series) {
        const std::string where = "series '" + s.name + "'";
        if (s.y.size() != s.x.size())
            failInput(name, where, std::to_string(s.x.size()) + " x values, " + std::to_string(s.y.size()) + " y values");
        const bool band = !s.bandLow.empty() || !s.bandHigh.empty();
        if (band && (s.bandLow.size() != s.x.size() || s.bandHigh.size() != s.x.size()))
            failInput(name, where, "band needs as many low and high values as x values");
        total += static_cast<long>(s.x.size());
        if (total > kMaxItems) failInput(name, where, "too many points");
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.x[i])) continue;
            r.xlo = std::min(r.xlo, s.x[i]), r.xhi = std::max(r.xhi, s.x[i]);
            for (double v : {s.y[i], band ? s.bandLow[i] : NAN, band ? s.bandHigh[i] : NAN})
                if (std::isfinite(v)) r.ylo = std::min(r.ylo, v), r.yhi = std::max(r.yhi, v);
        }
    }
    for (const MarkerLine& m : chart.horizontalLines)
        if (std::isfinite(m.at)) r.ylo = std::min(r.ylo, m.at), r.yhi = std::max(r.yhi, m.at);
    if (!std::isfinite(r.xlo)) r.xlo = 0, r.xhi = 1;
    if (!std::isfinite(r.ylo)) r.ylo = 0, r.yhi = 1;
    return r;
}

// x grid, ticks and labels, the labels thinned out so neighbours never touch; the bottom axis line.
void drawXAxis(Canvas& c, const PlotArea& a, const Axis& x) {
    std::vector<double> xt = ticksOf(x);
    int maxW = 0;
    for (double v : xt) maxW = std::max(maxW, Canvas::textWidth(tickLabel(v, x.step), kText));
    const double spacing = xt.size() > 1 ? a.xPixel(xt[1]) - a.xPixel(xt[0]) : 1e9;
    const int every = std::max(1, static_cast<int>(std::ceil((maxW + 12) / std::max(spacing, 1.0))));
    for (size_t i = 0; i < xt.size(); ++i) {
        const int px = static_cast<int>(std::lround(a.xPixel(xt[i])));
        if (px > a.left && px < a.right) c.fillRect(px, a.top, px + 1, a.bottom, kGrid);
        c.fillRect(px, a.bottom, px + 1, a.bottom + 6, kAxis);
        if (i % every) continue;
        const std::string s = tickLabel(xt[i], x.step);
        c.text(px - Canvas::textWidth(s, kText) / 2, a.bottom + 8, s, kBlack, kText);
    }
    c.fillRect(a.left - 1, a.bottom, a.right, a.bottom + 1, kAxis);
}

// A series' band, filled column by column between its low and high values.
void drawBand(Canvas& c, const PlotArea& a, const LineSeries& s, Rgb colour) {
    for (size_t i = 0; i + 1 < s.x.size(); ++i) {
        const double xs[2] = {s.x[i], s.x[i + 1]}, l[2] = {s.bandLow[i], s.bandLow[i + 1]},
                     h[2] = {s.bandHigh[i], s.bandHigh[i + 1]};
        bool ok = true;
        for (int j = 0; j < 2; ++j) ok = ok && std::isfinite(xs[j]) && std::isfinite(l[j]) && std::isfinite(h[j]);
        if (!ok || xs[1] <= xs[0]) continue;
        const double p0 = a.xPixel(xs[0]), p1 = a.xPixel(xs[1]);
        const int c0 = std::max(a.left, static_cast<int>(std::ceil(p0)));
        const int c1 = std::min(a.right, static_cast<int>(std::ceil(p1)) + (i + 2 == s.x.size() ? 1 : 0));
        for (int px = c0; px < c1; ++px) {
            const double t = std::clamp((px - p0) / (p1 - p0), 0.0, 1.0);
            double yl = a.yPixel(l[0] + t * (l[1] - l[0])), yh = a.yPixel(h[0] + t * (h[1] - h[0]));
            if (yl < yh) std::swap(yl, yh);
            const int r0 = std::max(a.top, static_cast<int>(std::lround(yh)));
            const int r1 = std::min(a.bottom, static_cast<int>(std::lround(yl)) + 1);
            c.blendRect(px, r0, px + 1, r1, colour, 0.22);
        }
    }
}

// A series' line, clipped to the data rectangle; a single point as a dot.
void drawSeriesLine(Canvas& c, const PlotArea& a, const LineSeries& s, Rgb colour) {
    for (size_t i = 0; i + 1 < s.x.size(); ++i) {
        double x0 = a.xPixel(s.x[i]), y0 = a.yPixel(s.y[i]), x1 = a.xPixel(s.x[i + 1]), y1 = a.yPixel(s.y[i + 1]);
        if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) continue;
        if (clipSegment(a, x0, y0, x1, y1)) c.line(x0, y0, x1, y1, colour, 2, s.dashed ? 6 : 0);
    }
    if (s.x.size() == 1 && std::isfinite(s.y[0]))
        c.circle(static_cast<int>(a.xPixel(s.x[0])), static_cast<int>(a.yPixel(s.y[0])), 3, colour, true);
}

bool inside(const MarkerLine& m, const Axis& axis) { return std::isfinite(m.at) && m.at >= axis.lo && m.at <= axis.hi; }

// Reference-line labels, drawn over the data on white so they stay readable.
void drawHorizontalLabels(Canvas& c, const PlotArea& a, const std::vector<MarkerLine>& lines, const Axis& y) {
    for (const MarkerLine& m : lines) {
        if (!inside(m, y) || m.label.empty()) continue;
        const int w = Canvas::textWidth(m.label, kText), tx = a.right - 8 - w;
        const int ty = static_cast<int>(a.yPixel(m.at)) - Canvas::textHeight(kText) - 4;
        c.fillRect(tx - 3, ty - 2, tx + w + 3, ty + Canvas::textHeight(kText) + 1, kWhite);
        c.text(tx, ty, m.label, kAxis, kText);
    }
}

// Vertical markers, dashed, each label beside its line (left of it where the right has no room).
void drawVerticalMarkers(Canvas& c, const PlotArea& a, const std::vector<MarkerLine>& markers, const Axis& x) {
    for (const MarkerLine& m : markers) {
        if (!inside(m, x)) continue;
        const double px = a.xPixel(m.at);
        c.line(px, a.top, px, a.bottom - 1, kBlack, 2, 6);
        if (!m.label.empty()) {
            const int w = Canvas::textWidth(m.label, kText);
            int tx = static_cast<int>(px) + 6;
            if (tx + w > a.right) tx = static_cast<int>(px) - 6 - w;
            c.fillRect(tx - 2, a.top + 2, tx + w + 2, a.top + 4 + Canvas::textHeight(kText), kWhite);
            c.text(tx, a.top + 4, m.label, kBlack, kText);
        }
    }
}

}  // namespace

Canvas drawLineChart(const LineChart& chart, int width, int height, ChartLayout* layout) {
    const std::string name = chartName("line chart", chart.title);
    if (chart.series.empty()) failInput(name, "", "needs at least one series");
    const DataRange r = lineChartRange(chart, name);
    const Axis x = limitAxis(niceAxis(r.xlo, r.xhi, 8, false), chart.xMin, chart.xMax, 8, name, "xMax must be above xMin");
    const double pad = 0.05 * (r.yhi - r.ylo);
    const Axis y =
        limitAxis(niceAxis(r.ylo - pad, r.yhi + pad, 6, true), chart.yMin, chart.yMax, 6, name, "yMax must be above yMin");

    std::vector<std::string> names;
    for (const LineSeries& s : chart.series) names.push_back(s.name);
    Frame f = layoutFrame(width, height, chart.title, chart.xLabel, chart.yLabel, tickLabels(y), names, 1);
    PlotArea& a = f.area;
    a.xMin = x.lo, a.xMax = x.hi, a.yMin = y.lo, a.yMax = y.hi;

    Canvas c(width, height);
    drawYAxis(c, a, y);
    drawXAxis(c, a, x);
    std::vector<Rgb> colours;
    for (const LineSeries& s : chart.series) colours.push_back(colourOf(s.name, chart.colours));
    // Bands first, all of them, so no band hides another series' line.
    for (size_t k = 0; k < chart.series.size(); ++k)
        if (!chart.series[k].bandLow.empty()) drawBand(c, a, chart.series[k], colours[k]);
    for (const MarkerLine& m : chart.horizontalLines) {
        if (!inside(m, y)) continue;
        const double py = a.yPixel(m.at);
        c.line(a.left, py, a.right - 1, py, kAxis, 2, 8);
    }
    for (size_t k = 0; k < chart.series.size(); ++k) drawSeriesLine(c, a, chart.series[k], colours[k]);
    drawHorizontalLabels(c, a, chart.horizontalLines, y);
    drawVerticalMarkers(c, a, chart.verticalMarkers, x);
    drawTitleAndLabels(c, f, chart.title, chart.xLabel, chart.yLabel);
    std::vector<LegendStyle> styles;
    for (const LineSeries& s : chart.series) styles.push_back({true, s.dashed, !s.bandLow.empty()});
    drawLegend(c, f, names, colours, styles);
    if (layout) *layout = ChartLayout{a, {}};
    return c;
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

Canvas drawBoxPlot(const BoxPlot& chart, int width, int height, ChartLayout* layout) {
    const std::string name = chartName("box plot", chart.title);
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
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    const double pad = 0.05 * (hi - lo);
    const Axis y =
        limitAxis(niceAxis(lo - pad, hi + pad, 6, true), chart.yMin, chart.yMax, 6, name, "yMax must be above yMin");

    const std::vector<std::string> yTicks = tickLabels(y);
    Frame probe = layoutFrame(width, height, chart.title, chart.xLabel, chart.yLabel, yTicks, {}, 1);
    const CategoryLabels fit = fitCategories(chart.names, double(probe.area.right - probe.area.left) / B);
    Frame f = layoutFrame(width, height, chart.title, chart.xLabel, chart.yLabel, yTicks, {}, fit.rows);
    PlotArea& a = f.area;
    a.xMin = 0, a.xMax = static_cast<double>(B), a.yMin = y.lo, a.yMax = y.hi;

    Canvas c(width, height);
    drawYAxis(c, a, y);
    ChartLayout out;
    out.bars.assign(1, std::vector<PixelRect>(B));
    const double slot = double(a.right - a.left) / B;
    auto py = [&](double v) { return static_cast<int>(std::lround(a.yPixel(std::clamp(v, y.lo, y.hi)))); };
    for (size_t i = 0; i < B; ++i) {
        const BoxSummary& b = boxes[i];
        if (b.count == 0) continue;
        const Rgb col = colourOf(chart.names[i], chart.colours);
        const double cx = a.left + slot * (i + 0.5);
        const double half = std::min(slot * 0.3, 50.0);
        const int x0 = static_cast<int>(std::lround(cx - half)), x1 = static_cast<int>(std::lround(cx + half));
        const int xc = static_cast<int>(std::lround(cx));
        // Whiskers behind the box.
        c.line(xc, py(b.whiskerLow), xc, py(b.q1), col, 2);
        c.line(xc, py(b.q3), xc, py(b.whiskerHigh), col, 2);
        c.line(cx - half / 2, py(b.whiskerLow), cx + half / 2, py(b.whiskerLow), col, 2);
        c.line(cx - half / 2, py(b.whiskerHigh), cx + half / 2, py(b.whiskerHigh), col, 2);
        PixelRect r{x0, py(b.q3), x1, py(b.q1) + 1};
        c.fillRect(r.x0, r.y0, r.x1, r.y1, lighten(col, 0.55));
        c.rect(r.x0, r.y0, r.x1, r.y1, col);
        c.rect(r.x0 + 1, r.y0 + 1, r.x1 - 1, r.y1 - 1, col);
        const int ym = py(b.median);
        c.fillRect(x0, ym - 1, x1, ym + 2, kBlack);
        for (double v : b.outliers)
            if (v >= y.lo && v <= y.hi) c.circle(xc, py(v), 4, col, false);
        out.bars[0][i] = r;
    }
    drawCategories(c, a, chart.names, fit);
    drawTitleAndLabels(c, f, chart.title, chart.xLabel, chart.yLabel);
    out.area = a;
    if (layout) *layout = out;
    return c;
}

}  // namespace headmotion
