// libFuzzer entry: the marker-CSV solver (gap filling, Procrustes reference, Kabsch) on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headmotion/error.h"
#include "headmotion/markers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const headmotion::MarkerMotion m = headmotion::parseMarkerMotion(text, "fuzz.csv");
        for (const headmotion::MarkerGap& g : m.gaps) (void)headmotion::describe(g);
    } catch (const headmotion::InputError&) {
    }
    return 0;
}
