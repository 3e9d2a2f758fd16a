#include "anti_aliasing.h"

#include <algorithm>
#include <cctype>

namespace headmotion::render {

const char* antiAliasingName(AntiAliasing aa) {
    switch (aa) {
    case AntiAliasing::kAuto: return "auto";
    case AntiAliasing::kFxaa: return "fxaa";
    case AntiAliasing::kMsaa: return "msaa4";
    case AntiAliasing::kNone: return "none";
    }
    return "auto";
}

std::string antiAliasingLabel(AntiAliasing aa, int msaaSamples) {
    return aa == AntiAliasing::kMsaa ? "msaa" + std::to_string(msaaSamples) : antiAliasingName(aa);
}

namespace {
constexpr AntiAliasing kEvery[] = {AntiAliasing::kAuto, AntiAliasing::kFxaa, AntiAliasing::kMsaa, AntiAliasing::kNone};
}  // namespace

std::vector<std::string> antiAliasingNames() {
    std::vector<std::string> names;
    for (AntiAliasing a : kEvery) names.push_back(antiAliasingName(a));
    return names;
}

bool parseAntiAliasing(const std::string& text, AntiAliasing& aa) {
    for (AntiAliasing a : kEvery)
        if (text == antiAliasingName(a)) {
            aa = a;
            return true;
        }
    return false;
}

bool isSoftwareRenderer(const std::string& glRenderer) {
    std::string r = glRenderer;
    std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const char* word : {"llvmpipe", "softpipe", "swrast", "software rasterizer"})
        if (r.find(word) != std::string::npos) return true;
    return false;
}

AntiAliasing resolveAntiAliasing(AntiAliasing aa, const std::string& glRenderer) {
    if (aa != AntiAliasing::kAuto) return aa;
    return isSoftwareRenderer(glRenderer) ? AntiAliasing::kFxaa : AntiAliasing::kMsaa;
}

std::string antiAliasingLine(AntiAliasing asked, AntiAliasing used, int msaaSamples, const std::string& glRenderer) {
    std::string line = "anti-aliasing: " + antiAliasingLabel(used, msaaSamples);
    if (asked == AntiAliasing::kAuto)
        line += std::string(" (auto: ") + (isSoftwareRenderer(glRenderer) ? "software" : "hardware") + " GL '" + glRenderer + "')";
    return line;
}

}  // namespace headmotion::render
