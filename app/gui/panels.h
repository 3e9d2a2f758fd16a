// The ImGui panels below the heads: controls, the take/experiment box, the alpha slider, the
// timeline, the SD bars (the paper's Figure 2) and local CCA over time. Plots are drawn with
// ImDrawList (no ImPlot in Debian).
#pragma once
#include "app_state.h"

namespace headmotion::gui {

class KeyEvents;

// A colour per system index, the same in every plot.
unsigned systemColour(std::size_t index);

void drawControls(AppState& app);                 // play, loop, gain, camera reset, systems, open, messages
void drawExperimentBox(AppState& app);            // take paths, run, progress bar, stage, time left, cancel
void drawAlphaBox(AppState& app);                 // alpha slider + epochs, retraining status
void handleKeys(AppState& app, KeyEvents& keys);  // this frame's key presses (key_events.h), unless typing
void drawTimeline(AppState& app, double t);       // speaking mask, waveform, selection, playhead; click seeks, drag selects
void drawSdPlot(const Session& session);          // SD and velocity SD per axis, grouped by system
void drawCcaPlot(const Session& session, double t);  // local CCA against ground truth over time

}  // namespace headmotion::gui
