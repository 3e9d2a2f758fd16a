// The ImGui panels below the heads: controls, the take/experiment box, the alpha slider, the
// timeline, the SD bars (the paper's Figure 2) and local CCA over time. Plots are drawn with
// ImDrawList (no ImPlot in Debian).
#pragma once
#include "app_state.h"

namespace headmotion::gui {

class KeyEvents;

// The system's colour (systems.h, as in the report's figures; the ground truth light grey).
unsigned systemColour(const SystemTrack& system);
// WCAG 2 contrast ratio of two ImGui-packed colours: (L1 + 0.05) / (L2 + 0.05) of their relative
// luminances, 1 to 21.
double contrastRatio(unsigned a, unsigned b);
// `colour` as text on `background`: itself when its contrast is at least 4.5:1 (WCAG AA), else
// mixed towards white just enough to reach it.
unsigned readableOn(unsigned colour, unsigned background);
// The panel's background (the window style's), packed.
unsigned panelBackground();

void drawControls(AppState& app);
void drawLiveBox(AppState& app);                  // the microphone toggle, live numbers, look-ahead, post-filter, save take                 // play, loop, gain, camera, split/take, systems, open
void drawCameraControls(OrbitCamera& camera);     // "frame head" (orbit, zoom and pan reset) and the mouse's help
void drawStatusLine(AppState& app);               // errors, warnings, progress, time left, retrain state: always visible
float statusLineHeight();                          // its height in window units
void drawViewSelector(AppState& app);             // the split and take shown (an experiment's)
void drawExperimentBox(AppState& app);            // take paths, run, progress bar, stage, time left, cancel
void drawAlphaBox(AppState& app);                 // alpha slider (snapping), typed alpha, cancel, retraining status
void drawAlphaSweepCurve(AppState& app);          // local CCA against every alpha trained so far
void handleKeys(AppState& app, KeyEvents& keys);  // this frame's key presses (key_events.h), unless typing
void drawTimeline(AppState& app, double t);       // speaking mask, waveform, selection, playhead; click seeks, drag selects
void drawSdPlot(const Session& session);          // SD and velocity SD per axis, grouped by visible system
void drawCcaPlot(const Session& session, double t);  // sliding local CCA against ground truth over time, legend
void drawHelp(AppState& app);                     // the help overlay (app.showHelp): every key and mouse action

}  // namespace headmotion::gui
