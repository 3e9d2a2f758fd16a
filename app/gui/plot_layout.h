// Where the panel's plots put their parts, in window units, so that nothing is drawn over anything
// else: the title on its own line, tick labels in margins, the legend in a column beside the
// curves (never over them), and text cut with ".." to the room it has.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace headmotion::gui {

struct Rect {
    float x = 0, y = 0, w = 0, h = 0;
    float right() const { return x + w; }
    float bottom() const { return y + h; }
    bool overlaps(const Rect& o) const { return x < o.right() && o.x < right() && y < o.bottom() && o.y < bottom(); }
};

// The width of `text` as ImGui draws it (needs an ImGui context).
float textWidth(const std::string& text);
// `text`, or as much of it as fits in `width` followed by "..".
std::string fitText(const std::string& text, float width, const std::function<float(const std::string&)>& measure = textWidth);

struct PlotLayout {
    Rect title;   // one line across the top
    Rect area;    // the curves or bars
    Rect yTicks;  // the tick labels left of the area
    Rect xTicks;  // the tick labels under the area (empty height when there are none)
    Rect legend;  // a column right of the area (empty width when there is no legend)
};
// The parts of a plot `box` with a legend `legendWidth` wide (0: none; at most 40 % of the box),
// tick labels `yTickWidth` wide and, when xTicks, a row of x tick labels; `line` is a text line's height.
PlotLayout plotLayout(const Rect& box, float line, float yTickWidth, bool xTicks, float legendWidth);

// Tick values covering [lo, hi]: multiples of 1, 2 or 5 times a power of ten, at most `most` of them.
std::vector<double> niceTicks(double lo, double hi, int most);

}  // namespace headmotion::gui
