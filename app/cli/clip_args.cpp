#include "clip_args.h"

#include <cstdio>

#include "headmotion/error.h"

namespace headmotion::cli {

std::vector<OptionSpec> headOptions() {
    return {
        {"head", "H.glb", "the head (.glb/.gltf); default: the ICT head from the assets, else the fallback head"},
        {"assets", "DIR", "asset folder searched first for the head (also $HEADMOTION_ASSETS)"},
        {"head-node", "NAME", "the node the rotation applies to (default: Head, else Neck)"},
        {"jaw-morph", "NAME", "the morph target that opens the mouth (default: jawOpen, mouthOpen, viseme_aa or MouthOpen, else a joint Jaw)"},
        {"jaw-joint", "NAME", "a jaw bone that opens the mouth by turning, instead of a morph target"},
    };
}

std::vector<OptionSpec> videoOptions(const std::string& defaultSize) {
    return {
        {"size", "WxH", "video frame size in pixels (default " + defaultSize + ")"},
        {"fps", "N", "video frame rate (default 25)"},
        {"aa", "auto|fxaa|msaa4|none", "anti-aliasing (default auto: FXAA on a software GL such as llvmpipe, 4x multisampling on a GPU)"},
        {"msaa", "N", "multisampling with N samples, 0 to 16, instead of --aa (0: none)"},
        {"preset", "NAME", "x264 preset, ultrafast to placebo (default superfast)"},
        {"blink", "on|off", "seeded eye blinks, the same frames in every clip of a take (default on)"},
        glOption(),
    };
}

OptionSpec glOption() {
    return {"gl", "auto|egl|osmesa", "the headless OpenGL (default auto: EGL when it offers a hardware renderer, else OSMesa)"};
}

render::GlChoice glChoice(const Args& args) {
    render::GlChoice choice = render::GlChoice::kAuto;
    render::parseGlChoice(args.word("gl", "auto", {"auto", "egl", "osmesa"}), choice);
    return choice;
}

render::HeadModel loadHead(const Args& args, render::LoadOptions load) {
    load.headNodeName = args.get("head-node", "");
    load.jawMorph = args.get("jaw-morph", "");
    load.jawJoint = args.get("jaw-joint", "");
    if (!load.jawMorph.empty() && !load.jawJoint.empty()) args.fail("--jaw-morph and --jaw-joint are two ways to open the mouth: give one");
    render::HeadModel model = render::loadHeadModel(args.has("head") ? args.get("head") : render::defaultHeadPath(args.get("assets", "")), load);
    // A head without a jaw or eyelids is said, not hidden.
    std::fprintf(stderr, "%s\n%s\n", render::jawDescription(model).c_str(), render::blinkDescription(model).c_str());
    return model;
}

render::ClipSettings videoSettings(const Args& args, const std::string& defaultSize, long maxFps) {
    render::ClipSettings s;
    parseFrameSize(args, defaultSize, 16, true, s.width, s.height);
    s.fps = int(args.integer("fps", 25, 1, maxFps));
    const std::string aa = args.word("aa", "auto", render::antiAliasingNames());
    render::parseAntiAliasing(aa, s.aa);
    if (args.has("msaa")) {
        if (args.has("aa")) args.fail("--aa and --msaa both choose the anti-aliasing: give one");
        s.msaa = int(args.integer("msaa", 4, 0, 16));
        s.aa = s.msaa > 0 ? render::AntiAliasing::kMsaa : render::AntiAliasing::kNone;
    }
    s.preset = args.word("preset", "superfast", {"ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow", "placebo"});
    const std::string blink = args.word("blink", "on", {"on", "off"});
    s.blinks.enabled = blink == "on";
    return s;
}

}  // namespace headmotion::cli
