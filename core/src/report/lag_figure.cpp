// lag.png: the lag analysis (lag.h) drawn with plot.h; the lag module computes, this draws.
#include <cmath>

#include "headmotion/lag.h"
#include "headmotion/plot.h"
#include "headmotion/report.h"

namespace headmotion {

void writeLagPng(const std::string& path, const std::vector<LagCurve>& curves) {
    std::vector<Canvas> panels;
    for (std::size_t i = 0; i < curves.size(); i += 3) {
        LineChart chart;
        chart.title = curves[i].feature + (curves[i].feature == "mfcc" ? ": first canonical correlation" : ": correlation");
        chart.xLabel = "lag (ms; > 0: the motion follows the speech)";
        chart.yLabel = "r";
        for (std::size_t a = i; a < i + 3 && a < curves.size(); ++a) {
            LineSeries s;
            s.name = curves[a].axis;
            for (std::size_t k = 0; k < curves[a].r.size(); ++k)
                if (std::isfinite(curves[a].r[k])) {
                    s.x.push_back(10.0 * curves[a].lagFrames[k]);
                    s.y.push_back(curves[a].r[k]);
                }
            chart.series.push_back(std::move(s));
            chart.horizontalLines.push_back({curves[a].chanceHigh, curves[a].axis + " chance 97.5%"});
        }
        chart.verticalMarkers.push_back({0.0, "0"});
        panels.push_back(drawLineChart(chart, 640, 420));
    }
    writePng(path, sideBySide(panels, 8));
}

}  // namespace headmotion
