// How rendered heads are anti-aliased: a post-process filter (FXAA, fxaa.h) on a software
// rasteriser, where multisampling is the frame's largest cost, and 4x multisampling on a
// hardware one, where it is cheap; either on request, or none.
#pragma once
#include <string>
#include <vector>

namespace headmotion::render {

enum class AntiAliasing { kAuto, kFxaa, kMsaa, kNone };

// "auto", "fxaa", "msaa4" (the samples in ClipSettings::msaa), "none".
const char* antiAliasingName(AntiAliasing aa);
// What is used, for logs and manifests: "fxaa", "none", or "msaa<samples>".
std::string antiAliasingLabel(AntiAliasing aa, int msaaSamples);
// Every name --aa takes, in the enum's order: "auto", "fxaa", "msaa4", "none".
std::vector<std::string> antiAliasingNames();
// The name as given to --aa; false for an unknown one.
bool parseAntiAliasing(const std::string& text, AntiAliasing& aa);
// Whether the GL_RENDERER string names a software rasteriser (Mesa's llvmpipe, softpipe,
// swrast, or a "Software Rasterizer").
bool isSoftwareRenderer(const std::string& glRenderer);
// auto: FXAA on a software rasteriser, else multisampling; any other choice as it is.
AntiAliasing resolveAntiAliasing(AntiAliasing aa, const std::string& glRenderer);
// The log line: "anti-aliasing: fxaa (auto: software GL 'llvmpipe ...')" for `asked` resolved
// to `used` on `glRenderer`.
std::string antiAliasingLine(AntiAliasing asked, AntiAliasing used, int msaaSamples, const std::string& glRenderer);

}  // namespace headmotion::render
