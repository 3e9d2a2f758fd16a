// libFuzzer entry: the BVH parser on arbitrary bytes, then the head-motion path on what parses.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headmotion/bvh.h"
#include "headmotion/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const headmotion::Bvh bvh = headmotion::parseBvh(text, "fuzz.bvh");
        // Keep each input cheap: orientation of the deepest joint over all frames.
        if (double(bvh.frames()) * double(bvh.joints.size()) < 2e5 && bvh.duration() < 600) {
            const std::vector<std::string> names = headmotion::jointNames(bvh);
            if (!names.empty()) {
                const headmotion::MotionTrack m = headmotion::headMotion(bvh, names.back(), names.front());
                (void)m;
            }
            (void)headmotion::formatBvh(bvh);
        }
    } catch (const headmotion::InputError&) {
    }
    return 0;
}
