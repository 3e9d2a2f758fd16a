// seriesColour: one colour per named series, the registry's for systems (systems.h).
#include "headmotion/plot.h"

#include "headmotion/systems.h"

#include <cctype>
#include <cstring>

namespace headmotion {

Rgb seriesColour(const std::string& name) {
    if (const SystemInfo* s = findSystem(name)) return {s->rgb[0], s->rgb[1], s->rgb[2]};  // systems.h: one colour per system
    for (const SystemInfo& s : systemRegistry())
        if (s.label == name || s.shortLabel == name) return {s.rgb[0], s.rgb[1], s.rgb[2]};
    std::string n;
    for (char ch : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    bool post = false;
    for (const char* suffix : {" + post-filter", "_postfilter", "-postfilter", "+postfilter", "_pf", "-pf", "+pf"}) {
        const size_t len = std::strlen(suffix);
        if (n.size() > len && n.compare(n.size() - len, len, suffix) == 0) {
            n.resize(n.size() - len);
            post = true;
            break;
        }
    }
    struct Known {
        const char* name;
        Rgb colour;
    };
    // Tableau-10 hues: distinct for colour-blind readers in most pairs, and print well.
    static const Known known[] = {
        {"truth", {40, 40, 40}},    {"groundtruth", {40, 40, 40}}, {"ground_truth", {40, 40, 40}},
        {"ground truth", {40, 40, 40}}, {"gt", {40, 40, 40}},     {"chance", {150, 150, 150}},
        {"mfcc", {31, 119, 180}},   {"ae", {255, 127, 14}},        {"cccae", {44, 160, 44}},
        {"fbank", {148, 103, 189}}, {"f0e", {140, 86, 75}},        {"f0+e", {140, 86, 75}},
        {"waveform", {227, 119, 194}}, {"wave", {227, 119, 194}},  {"w_ae", {255, 127, 14}},
        {"w_cccae", {44, 160, 44}}, {"m_mfcc", {31, 119, 180}},    {"m_ae", {255, 127, 14}},
        {"m_cccae", {44, 160, 44}},
        {"rx", {214, 39, 40}},      {"ry", {23, 190, 207}},        {"rz", {188, 189, 34}},  // rotation axes
    };
    static const Rgb palette[] = {{214, 39, 40}, {188, 189, 34}, {23, 190, 207}, {127, 127, 127},
                                  {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {197, 176, 213}};
    Rgb c{};
    bool found = false;
    for (const Known& k : known)
        if (n == k.name) {
            c = k.colour;
            found = true;
            break;
        }
    if (!found) {
        uint32_t h = 2166136261u;  // FNV-1a: stable across runs and platforms
        for (char ch : n) h = (h ^ static_cast<unsigned char>(ch)) * 16777619u;
        c = palette[h % (sizeof(palette) / sizeof(palette[0]))];
    }
    if (post) c = {static_cast<uint8_t>(c.r * 0.6), static_cast<uint8_t>(c.g * 0.6), static_cast<uint8_t>(c.b * 0.6)};
    return c;
}

}  // namespace headmotion
