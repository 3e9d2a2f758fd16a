// libFuzzer entry on arbitrary bytes: the CSV reader, and a head-motion CSV read and put on the frame grid.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headmotion/error.h"
#include "headmotion/markers.h"
#include "headmotion/motion_csv.h"
#include "headmotion/table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)headmotion::parseCsv(text, "fuzz.csv");
    } catch (const headmotion::InputError&) {
    }
    try {
        (void)headmotion::onFrameGrid(headmotion::parseMotionCsv(text, "fuzz.csv", headmotion::Takes::one));
    } catch (const headmotion::InputError&) {
    }
    return 0;
}
