// headmotion export: head motion to BVH or glTF for Blender.
#include <cstdio>

#include "commands.h"
#include "headmotion/error.h"
#include "headmotion/export.h"

namespace headmotion::cli {

static int runExport(const Args& args) {
    const std::string format = args.get("format"), in = args.get("motion"), out = args.get("out");
    if (format != "bvh" && format != "gltf") args.fail("--format must be bvh or gltf, not '" + format + "'");
    const MotionTrack m = readMotionForExport(in);
    if (format == "bvh")
        exportBvh(m, out);
    else
        exportGltf(m, out);
    std::fprintf(stderr, "export: %lld frames at %.0f Hz from %s -> %s (%s)\n", (long long)m.frames(), m.rate, in.c_str(), out.c_str(),
                 format == "bvh" ? "Hips-Spine-Neck-Head skeleton, Head channels Zrotation Yrotation Xrotation in degrees"
                                 : "glTF 2.0 Neck->Head, LINEAR quaternion rotation channel");
    return 0;
}

Command exportCommand() {
    return {{"export",
             "Head motion (a prediction CSV time,rx,ry,rz, a BVH or a marker CSV) to a neck-head BVH\n"
             "(Euler order ZYX: R = Rz*Ry*Rx, degrees) or a glTF 2.0 animation clip (.gltf or .glb) for Blender.",
             {{"motion", "P.csv", "head motion: prediction/rotation CSV, BVH or marker CSV"},
              {"format", "F", "bvh | gltf"},
              {"out", "F", "output file (.bvh; .gltf or .glb)"}}},
            runExport};
}

}  // namespace headmotion::cli
