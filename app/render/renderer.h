// Drawing heads with OpenGL 3.3 core: skinning (any number of joints, 4 weights a vertex) and
// morph targets on the GPU, key/fill/rim lighting, into an offscreen 4x MSAA target or into
// whatever framebuffer is bound (the GUI's window). Needs a current 3.3+ core context (see
// headless_gl.h for the headless one); GL objects are made and freed on that context.
//
//   HeadlessGl gl;                                      // or a GLFW window's context
//   HeadRenderer heads(model, shaderDirectory());       // uploads the model once
//   OffscreenTarget target(1280, 720);                  // 4x MSAA colour + depth
//   target.begin();
//   heads.draw({{.viewport = {0, 0, 640, 720}, .camera = cam, .pose = pose}, ...});
//   std::vector<uint8_t> rgba = target.finish();        // resolved, top row first
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "head_model.h"

namespace headmotion::render {

// Where the GLSL files are: $HEADMOTION_SHADERS if set, else the source tree's shaders/.
std::string shaderDirectory();

struct Viewport {
    int x = 0, y = 0, width = 0, height = 0;  // pixels, y from the TOP of the target
};

struct HeadInstance {
    Viewport viewport;
    Camera camera;
    HeadPose pose;
    glm::vec3 background{0.16f, 0.17f, 0.19f};
    // Clear the viewport to `background` first. A scissored clear is slow on llvmpipe (it is
    // drawn, not fast-cleared): when heads tile a target, clear it whole in begin() instead.
    bool clear = true;
    // Closed scanned heads hide their back faces anyway; culling them halves llvmpipe's
    // rasterisation. Materials marked doubleSided (glTF) are never culled; false draws every
    // back face of the others too (for a mesh whose inside shows).
    bool cullBackFaces = true;
};

class HeadRenderer {
public:
    // Uploads every primitive of `model` (which may be freed afterwards).
    HeadRenderer(const HeadModel& model, const std::string& shaderDir);
    ~HeadRenderer();
    HeadRenderer(const HeadRenderer&) = delete;
    HeadRenderer& operator=(const HeadRenderer&) = delete;

    // Clears each viewport to its background and draws one head in it. `targetHeight` is the
    // bound framebuffer's height (viewports are given from the top).
    void draw(const std::vector<HeadInstance>& heads, int targetHeight);

    std::size_t triangleCount() const { return triangles_; }

private:
    struct Gpu;
    std::unique_ptr<Gpu> gpu_;
    std::size_t triangles_ = 0;
};

// A w x h framebuffer with `samples`-times multisampling, resolved for read-back.
class OffscreenTarget {
public:
    OffscreenTarget(int width, int height, int samples = 4);
    ~OffscreenTarget();
    OffscreenTarget(const OffscreenTarget&) = delete;
    OffscreenTarget& operator=(const OffscreenTarget&) = delete;

    void begin();                                  // binds it and sets the viewport
    void begin(const glm::vec3& clearColour);      // the same, and clears colour and depth
    std::vector<uint8_t> finish();                 // resolves; RGBA, top row first
    void finish(std::vector<uint8_t>& rgba);       // the same into a reused buffer
    // After begin(clearColour): resolves only `regions` (viewports from the top, e.g.
    // headScreenRect boxes) and fills the rest of the image with the clear colour, which saves
    // most of the 4x MSAA resolve for a grid of small heads. Whatever is drawn outside is lost.
    // (Clearing only the regions, a scissored clear, measured no faster than the full clear.)
    void finish(std::vector<uint8_t>& rgba, const std::vector<Viewport>& regions);
    // Resolves and reads back only `regions` into `rgba` (width*height*4, top row first),
    // leaving its other pixels as they are: for a frame loop that keeps the picture around the
    // heads (background, separators, labels) from frame to frame and restores the previous
    // frame's regions itself. Skips the clear and the full-frame read-back and flip.
    void finishRegions(std::vector<uint8_t>& rgba, const std::vector<Viewport>& regions);
    // The same resolve without the read-back, for a picture that stays on the GPU: the result
    // is in resolvedFramebuffer().
    void resolve(const std::vector<Viewport>& regions);
    unsigned resolvedFramebuffer() const { return resolveFbo_; }
    // The framebuffer drawn into: single-sampled when samples() == 0, so it can be read as it is.
    unsigned drawFramebuffer() const { return msaaFbo_; }
    int width() const { return width_; }
    int height() const { return height_; }
    int samples() const { return samples_; }

private:
    int width_, height_, samples_;
    unsigned msaaFbo_ = 0, msaaColor_ = 0, msaaDepth_ = 0, resolveFbo_ = 0, resolveColor_ = 0;
    std::vector<uint8_t> bottomUp_;
    glm::vec3 clearColour_{0.0f};
    void readBack(std::vector<uint8_t>& rgba);
};

// "OpenGL 4.5 (Core Profile) Mesa 22.3.6 / llvmpipe ..." for logs.
std::string glDescription();
// The current context's GL_RENDERER ("llvmpipe (LLVM 15.0.6, 256 bits)"), or "unknown".
std::string glRenderer();

}  // namespace headmotion::render
