// libFuzzer entry: the CSV reader and the rotation-CSV reader on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headmotion/error.h"
#include "headmotion/markers.h"
#include "headmotion/table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)headmotion::parseCsv(text, "fuzz.csv");
    } catch (const headmotion::InputError&) {
    }
    try {
        (void)headmotion::parseRotationCsv(text, "fuzz.csv");
    } catch (const headmotion::InputError&) {
    }
    return 0;
}
