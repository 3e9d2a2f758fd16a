// The one place a headless GL context is chosen (`--gl auto|egl|osmesa` of render, mushra and
// screenshot): EGL (egl_context.h: a GPU where there is one) or OSMesa (osmesa_context.h, always
// llvmpipe). auto takes EGL when its renderer is hardware (isSoftwareRenderer, anti_aliasing.h),
// else OSMesa, the path the golden images are drawn on; on llvmpipe both give the same frames
// (tests/render/test_headless_gl.cpp).
//
//   HeadlessGl gl(GlChoice::kAuto);   // current on this thread until destroyed
//   std::fprintf(stderr, "GL: %s\n", gl.description().c_str());
#pragma once
#include <memory>
#include <string>

namespace headmotion::render {

enum class GlChoice { kAuto, kEgl, kOsMesa };

// "auto", "egl", "osmesa".
const char* glChoiceName(GlChoice choice);
// The name as given to --gl; false for an unknown one.
bool parseGlChoice(const std::string& text, GlChoice& choice);

class EglContext;
class OsMesaContext;

class HeadlessGl {
public:
    // kEgl: an EGL context, else InputError("--gl egl: EGL: <what failed>") (the machine refuses
    // the value: exit 2). kOsMesa: OSMesa, else std::runtime_error. kAuto: EGL when its renderer
    // is hardware, else OSMesa; EGL failing is then no error, only the reason OSMesa was taken.
    explicit HeadlessGl(GlChoice choice = GlChoice::kAuto);
    ~HeadlessGl();
    HeadlessGl(const HeadlessGl&) = delete;
    HeadlessGl& operator=(const HeadlessGl&) = delete;

    // The path taken: GlChoice::kEgl or GlChoice::kOsMesa.
    GlChoice path() const { return path_; }
    // The context's GL_RENDERER string.
    const std::string& renderer() const { return renderer_; }
    // For logs: "EGL (llvmpipe (LLVM 15.0.6, 256 bits))"; under auto, why OSMesa was taken
    // ("OSMesa (llvmpipe ...; auto: EGL's renderer is software)").
    std::string description() const;

private:
    std::unique_ptr<EglContext> egl_;
    std::unique_ptr<OsMesaContext> osmesa_;
    GlChoice path_ = GlChoice::kOsMesa;
    std::string renderer_, autoReason_;
};

}  // namespace headmotion::render
