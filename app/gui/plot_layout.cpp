#include "plot_layout.h"

#include <algorithm>
#include <cmath>

#include <imgui.h>

namespace headmotion::gui {

float textWidth(const std::string& text) { return ImGui::CalcTextSize(text.c_str()).x; }

std::string fitText(const std::string& text, float width, const std::function<float(const std::string&)>& measure) {
    if (measure(text) <= width) return text;
    std::string cut = text;
    while (!cut.empty() && measure(cut + "..") > width) cut.pop_back();
    return cut + "..";
}

PlotLayout plotLayout(const Rect& box, float line, float yTickWidth, bool xTicks, float legendWidth) {
    PlotLayout p;
    p.title = {box.x + 4, box.y + 2, std::max(0.0f, box.w - 8), line};
    const float legend = std::min(legendWidth, 0.4f * box.w);
    const float top = p.title.bottom() + 2, bottom = box.bottom() - (xTicks ? line + 2 : 4);
    p.yTicks = {box.x + 2, top, yTickWidth, std::max(0.0f, bottom - top)};
    const float left = p.yTicks.right() + 4, right = box.right() - (legend > 0 ? legend + 8 : 4);
    p.area = {left, top, std::max(0.0f, right - left), std::max(0.0f, bottom - top)};
    p.xTicks = {left, p.area.bottom() + 1, p.area.w, xTicks ? line : 0.0f};
    p.legend = {p.area.right() + 6, top, legend, p.area.h};
    return p;
}

std::vector<double> niceTicks(double lo, double hi, int most) {
    std::vector<double> out;
    if (!(hi > lo) || most < 2) return out;
    // The finest 1-2-5 step that gives at most `most` ticks.
    const double power = std::pow(10.0, std::floor(std::log10((hi - lo) / double(most))) - 1);
    double step = 0;
    for (int e = 0; e < 4 && step == 0; ++e)
        for (double m : {1.0, 2.0, 5.0}) {
            const double s = m * power * std::pow(10.0, e);
            if (std::floor(hi / s + 1e-9) - std::ceil(lo / s - 1e-9) + 1 <= most) {
                step = s;
                break;
            }
        }
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    return out;
}

}  // namespace headmotion::gui
