// The lag figure (lag.h's curves drawn with plot.h): the lag module computes, this draws.
#include <cmath>
#include <cstdio>

#include "headmotion/lag.h"
#include "headmotion/plot.h"
#include "headmotion/report.h"

namespace headmotion {

ReportFigure lagFigure(const std::vector<LagCurve>& curves) {
    std::vector<Figure> panels;
    const std::size_t features = (curves.size() + 2) / 3;
    // The panels share the text width of a two-column paper (two columns and their gap).
    const double width = (2 * kColumnWidth + 8 - 8 * double(features - 1)) / double(std::max<std::size_t>(features, 1));
    double maxLag = 0;
    for (std::size_t i = 0; i < curves.size(); i += 3) {
        LineChart chart;
        const std::string& f = curves[i].feature;
        chart.title = f == "mfcc" ? "MFCC" : f == "f0" ? "F0" : f;
        chart.xLabel = "lag (ms)";
        chart.yLabel = f == "mfcc" ? "first canonical correlation" : "correlation r";
        for (std::size_t a = i; a < i + 3 && a < curves.size(); ++a) {
            LineSeries s;
            s.name = curves[a].axis;
            for (std::size_t k = 0; k < curves[a].r.size(); ++k)
                if (std::isfinite(curves[a].r[k])) {
                    s.x.push_back(10.0 * curves[a].lagFrames[k]);
                    s.y.push_back(curves[a].r[k]);
                    maxLag = std::max(maxLag, std::abs(s.x.back()));
                }
            if (s.x.empty()) continue;
            chart.series.push_back(s);
            chart.horizontalLines.push_back({curves[a].chanceHigh, curves[a].axis + " chance", seriesColour(curves[a].axis), true});
        }
        chart.verticalMarkers.push_back({0.0, ""});
        if (!chart.series.empty()) panels.push_back(drawLineChart(chart, {width, 190}));
    }
    char lags[64];
    std::snprintf(lags, sizeof lags, "%.0f", maxLag);
    return {"lag", sideBySide(panels),
            std::string("Correlation of each speech feature's frame-to-frame change with each rotation axis's at lags of -") + lags +
                " to +" + lags + " ms over the speaking frames (> 0: the motion follows the speech); dotted: each axis's "
                "97.5th percentile of circularly shifted motion; dashed: zero lag."};
}

}  // namespace headmotion
