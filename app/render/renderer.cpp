// The GL side of the head renderer. Joint matrices and morph deltas live in texture buffers so
// neither the joint count nor the target count is limited by uniform space; all heads of a
// frame share one joint upload (orphaned each frame, so llvmpipe never waits on a buffer still
// in use by the previous frame's draws).
#include "renderer.h"
#include "build_paths.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <glm/gtc/type_ptr.hpp>

#include "gl.h"
#include "headmotion/error.h"
#include "headmotion/table.h"

namespace headmotion::render {
namespace {

constexpr int kMaxActiveMorphs = 8;

std::string readText(const std::string& path) {
    try {
        return readTextFile(path, std::size_t(1) << 20, "shader");
    } catch (const InputError& e) {
        throw std::runtime_error(std::string(e.what()) + " (set HEADMOTION_SHADERS to the shaders/ folder)");
    }
}

GLuint compile(GLenum type, const std::string& source, const std::string& name) {
    GLuint s = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        throw std::runtime_error(name + ": shader does not compile: " + log);
    }
    return s;
}

// The fragment shader's variants, each built with its #define: llvmpipe runs both sides of a
// branch on a uniform, so a texture lookup behind `if (uHasTexture)` cost every pixel (12 ms
// of CPU a frame for 4 heads at 4x MSAA), and so would the iris of the eyes.
enum Variant { kPlain, kTextured, kEyeWhite, kVariants };
const char* const kVariantDefine[kVariants] = {nullptr, "BASE_COLOR_TEXTURE", "EYE_WHITE"};

GLuint program(const std::string& dir, Variant variant) {
    const GLuint vs = compile(GL_VERTEX_SHADER, readText(dir + "/head.vert"), dir + "/head.vert");
    std::string fragment = readText(dir + "/head.frag");
    if (kVariantDefine[variant]) fragment.insert(fragment.find('\n') + 1, std::string("#define ") + kVariantDefine[variant] + "\n");
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment, dir + "/head.frag");
    GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        glDeleteProgram(p);
        throw std::runtime_error(dir + "/head.{vert,frag}: shaders do not link: " + log);
    }
    return p;
}

}  // namespace

std::string shaderDirectory() {
    if (const char* env = std::getenv("HEADMOTION_SHADERS"); env && *env) return env;
    return HEADMOTION_SHADER_DIR;
}

std::string glDescription() {
    const GLubyte* version = glGetString(GL_VERSION);
    return "OpenGL " + (version ? std::string(reinterpret_cast<const char*>(version)) : std::string("?")) + " / " + glRenderer();
}

std::string glRenderer() {
    const GLubyte* r = glGetString(GL_RENDERER);
    return r ? reinterpret_cast<const char*>(r) : "unknown";
}

struct HeadRenderer::Gpu {
    struct Prim {
        GLuint vao = 0, buffers[6] = {0, 0, 0, 0, 0, 0};
        GLuint morphBuffer = 0, morphTexture = 0;
        GLsizei indexCount = 0;
        int vertexCount = 0, targetCount = 0;
        int material = -1;
        bool skinned = false;
        bool eyeWhite = false;  // an untextured eye white: the EYE_WHITE variant paints its iris
        EyeShape eye;
    };
    struct DrawNode {
        int node = -1, skin = -1, mesh = -1;
        std::vector<Prim> prims;
    };
    struct Program {
        GLuint id = 0;
        GLint viewProjection, view, model, skinned, jointBase, morphCount, morphTarget, morphWeight, morphVertexCount,
            baseColor, metallic, roughness, joints, morphs, texture, eyeCentre, irisColour;
    };
    Program programs[kVariants];
    glm::vec3 irisColour{0.22f, 0.13f, 0.07f};  // the model's iris material's, else a brown
    GLuint jointBuffer = 0, jointTexture = 0;
    GLuint whiteTexture = 0;
    std::vector<GLuint> textures;  // one per image
    std::vector<DrawNode> draws;
    HeadModel model;  // nodes, skins, materials, mesh morph info (geometry arrays dropped)
    std::vector<float> jointScratch;
};

HeadRenderer::HeadRenderer(const HeadModel& model, const std::string& shaderDir) : gpu_(std::make_unique<Gpu>()) {
    Gpu& g = *gpu_;
    for (int v = 0; v < kVariants; ++v) {
        const GLuint id = program(shaderDir, Variant(v));
        auto loc = [&](const char* n) { return glGetUniformLocation(id, n); };
        g.programs[v] = {id, loc("uViewProjection"), loc("uView"), loc("uModel"), loc("uSkinned"), loc("uJointBase"),
                                loc("uMorphCount"), loc("uMorphTarget"), loc("uMorphWeight"), loc("uMorphVertexCount"),
                                loc("uBaseColor"), loc("uMetallic"), loc("uRoughness"), loc("uJointMatrices"),
                                loc("uMorphDeltas"), loc("uBaseColorTexture"), loc("uEyeCentre"), loc("uIrisColour")};
    }
    for (std::size_t m = 0; m < model.materials.size(); ++m)
        if (isIris(model, int(m))) g.irisColour = glm::vec3(model.materials[m].baseColor);

    glGenBuffers(1, &g.jointBuffer);
    glBindBuffer(GL_TEXTURE_BUFFER, g.jointBuffer);
    glBufferData(GL_TEXTURE_BUFFER, 64, nullptr, GL_STREAM_DRAW);
    glGenTextures(1, &g.jointTexture);
    glBindTexture(GL_TEXTURE_BUFFER, g.jointTexture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, g.jointBuffer);

    const uint8_t white[4] = {255, 255, 255, 255};
    glGenTextures(1, &g.whiteTexture);
    glBindTexture(GL_TEXTURE_2D, g.whiteTexture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    for (const Image& img : model.images) {
        GLuint t;
        glGenTextures(1, &t);
        glBindTexture(GL_TEXTURE_2D, t);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        // glTF's first image row is the top, which is where v = 0 samples: no flip needed.
        glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, img.width, img.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
        glGenerateMipmap(GL_TEXTURE_2D);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        g.textures.push_back(t);
    }

    for (std::size_t n = 0; n < model.nodes.size(); ++n) {
        const Node& node = model.nodes[n];
        if (node.mesh < 0) continue;
        Gpu::DrawNode d;
        d.node = int(n);
        d.skin = node.skin;
        d.mesh = node.mesh;
        for (const Primitive& p : model.meshes[node.mesh].primitives) {
            if (p.indices.empty()) continue;
            Gpu::Prim gp;
            gp.indexCount = GLsizei(p.indices.size());
            gp.vertexCount = int(p.positions.size());
            gp.material = p.material;
            gp.skinned = node.skin >= 0 && !p.joints.empty();
            gp.eyeWhite = isEyeWhite(model, p.material) && model.materials[p.material].baseColorImage < 0;
            if (gp.eyeWhite) gp.eye = eyeShape(p);
            glGenVertexArrays(1, &gp.vao);
            glBindVertexArray(gp.vao);
            glGenBuffers(6, gp.buffers);
            auto attribute = [&](int slot, GLuint buffer, const void* data, std::size_t bytes, int comps, GLenum type, bool integer) {
                glBindBuffer(GL_ARRAY_BUFFER, buffer);
                glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
                glEnableVertexAttribArray(slot);
                if (integer) glVertexAttribIPointer(slot, comps, type, 0, nullptr);
                else glVertexAttribPointer(slot, comps, type, GL_FALSE, 0, nullptr);
            };
            attribute(0, gp.buffers[0], p.positions.data(), p.positions.size() * sizeof(glm::vec3), 3, GL_FLOAT, false);
            attribute(1, gp.buffers[1], p.normals.data(), p.normals.size() * sizeof(glm::vec3), 3, GL_FLOAT, false);
            if (!p.uvs.empty()) attribute(2, gp.buffers[2], p.uvs.data(), p.uvs.size() * sizeof(glm::vec2), 2, GL_FLOAT, false);
            else glVertexAttrib2f(2, 0.0f, 0.0f);
            if (gp.skinned) {
                attribute(3, gp.buffers[3], p.joints.data(), p.joints.size() * sizeof(glm::u16vec4), 4, GL_UNSIGNED_SHORT, true);
                attribute(4, gp.buffers[4], p.weights.data(), p.weights.size() * sizeof(glm::vec4), 4, GL_FLOAT, false);
            }
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gp.buffers[5]);
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(p.indices.size() * sizeof(uint32_t)), p.indices.data(), GL_STATIC_DRAW);
            glBindVertexArray(0);
            if (!p.targets.empty()) {
                // [target][vertex] -> (position delta, normal delta), two RGBA32F texels.
                std::vector<glm::vec4> deltas(p.targets.size() * p.positions.size() * 2, glm::vec4(0.0f));
                for (std::size_t t = 0; t < p.targets.size(); ++t)
                    for (std::size_t v = 0; v < p.positions.size(); ++v) {
                        deltas[(t * p.positions.size() + v) * 2] = glm::vec4(p.targets[t].positionDelta[v], 0.0f);
                        deltas[(t * p.positions.size() + v) * 2 + 1] = glm::vec4(p.targets[t].normalDelta[v], 0.0f);
                    }
                glGenBuffers(1, &gp.morphBuffer);
                glBindBuffer(GL_TEXTURE_BUFFER, gp.morphBuffer);
                glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(deltas.size() * sizeof(glm::vec4)), deltas.data(), GL_STATIC_DRAW);
                glGenTextures(1, &gp.morphTexture);
                glBindTexture(GL_TEXTURE_BUFFER, gp.morphTexture);
                glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, gp.morphBuffer);
                gp.targetCount = int(p.targets.size());
            }
            triangles_ += p.indices.size() / 3;
            d.prims.push_back(gp);
        }
        g.draws.push_back(std::move(d));
    }
    // Keep what drawing needs without the vertex arrays.
    g.model.nodes = model.nodes;
    g.model.roots = model.roots;
    g.model.skins = model.skins;
    g.model.materials = model.materials;
    g.model.headNode = model.headNode;
    g.model.pivot = model.pivot;
    g.model.jawNode = model.jawNode;
    g.model.jawAxis = model.jawAxis;
    for (const Mesh& m : model.meshes) {
        Mesh light;
        light.defaultWeights = m.defaultWeights;
        light.jawOpenTarget = m.jawOpenTarget;
        light.blinkTargets = m.blinkTargets;
        g.model.meshes.push_back(std::move(light));
    }
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while uploading " + model.path);
}

HeadRenderer::~HeadRenderer() {
    Gpu& g = *gpu_;
    for (auto& d : g.draws)
        for (auto& p : d.prims) {
            glDeleteVertexArrays(1, &p.vao);
            glDeleteBuffers(6, p.buffers);
            if (p.morphBuffer) glDeleteBuffers(1, &p.morphBuffer);
            if (p.morphTexture) glDeleteTextures(1, &p.morphTexture);
        }
    if (!g.textures.empty()) glDeleteTextures(GLsizei(g.textures.size()), g.textures.data());
    glDeleteTextures(1, &g.whiteTexture);
    glDeleteTextures(1, &g.jointTexture);
    glDeleteBuffers(1, &g.jointBuffer);
    for (const Gpu::Program& p : g.programs) glDeleteProgram(p.id);
}

void HeadRenderer::draw(const std::vector<HeadInstance>& heads, int targetHeight) {
    Gpu& g = *gpu_;
    // One joint upload for the frame: head h, skin s starts at jointBase[h][s] matrices.
    std::vector<std::vector<int>> jointBase(heads.size(), std::vector<int>(g.model.skins.size(), 0));
    g.jointScratch.clear();
    std::vector<PoseMatrices> poses;
    poses.reserve(heads.size());
    for (std::size_t h = 0; h < heads.size(); ++h) {
        poses.push_back(computePose(g.model, heads[h].pose.rotvec, heads[h].pose.jawOpen));
        for (std::size_t s = 0; s < g.model.skins.size(); ++s) {
            jointBase[h][s] = int(g.jointScratch.size() / 16);
            for (const glm::mat4& m : poses.back().joints[s]) g.jointScratch.insert(g.jointScratch.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
        }
    }
    if (g.jointScratch.empty()) g.jointScratch.assign(16, 0.0f);
    glBindBuffer(GL_TEXTURE_BUFFER, g.jointBuffer);
    glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(g.jointScratch.size() * sizeof(float)), g.jointScratch.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);

    for (const Gpu::Program& p : g.programs) {
        glUseProgram(p.id);
        glUniform1i(p.joints, 0);
        glUniform1i(p.morphs, 1);
        glUniform1i(p.texture, 2);
    }
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_BUFFER, g.jointTexture);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glDisable(GL_BLEND);
    glEnable(GL_SCISSOR_TEST);
    for (std::size_t h = 0; h < heads.size(); ++h) {
        const HeadInstance& head = heads[h];
        const Viewport& v = head.viewport;
        if (v.width <= 0 || v.height <= 0) continue;
        const int glY = targetHeight - v.y - v.height;
        glViewport(v.x, glY, v.width, v.height);
        glScissor(v.x, glY, v.width, v.height);
        if (head.clear) {
            glClearColor(head.background.r, head.background.g, head.background.b, 1.0f);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        }
        const glm::mat4 viewProjection = head.camera.projection * head.camera.view;
        for (const auto& d : g.draws) {
            const Mesh& mesh = g.model.meshes[d.mesh];
            // Active morphs: the mesh's default weights, with jawOpen and blink from the pose.
            int targets[kMaxActiveMorphs];
            float weights[kMaxActiveMorphs];
            int active = 0;
            for (std::size_t t = 0; t < mesh.defaultWeights.size() && active < kMaxActiveMorphs; ++t) {
                const float w = morphWeight(mesh, int(t), head.pose);
                if (w != 0.0f) { targets[active] = int(t); weights[active] = w; ++active; }
            }
            for (const auto& p : d.prims) {
                Material mat;
                if (p.material >= 0) mat = g.model.materials[p.material];
                const Gpu::Program& u = g.programs[p.eyeWhite ? kEyeWhite : mat.baseColorImage >= 0 ? kTextured : kPlain];
                glUseProgram(u.id);
                if (p.eyeWhite) {
                    glUniform3fv(u.eyeCentre, 2, glm::value_ptr(p.eye.centre[0]));
                    glUniform3fv(u.irisColour, 1, glm::value_ptr(g.irisColour));
                }
                glUniformMatrix4fv(u.viewProjection, 1, GL_FALSE, glm::value_ptr(viewProjection));
                glUniformMatrix4fv(u.view, 1, GL_FALSE, glm::value_ptr(head.camera.view));
                glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(poses[h].nodeGlobal[d.node]));
                glUniform1i(u.jointBase, d.skin >= 0 ? jointBase[h][d.skin] : 0);
                glUniform1i(u.skinned, p.skinned ? 1 : 0);
                const int count = p.targetCount > 0 ? active : 0;
                glUniform1i(u.morphCount, count);
                if (count > 0) {
                    glUniform1iv(u.morphTarget, count, targets);
                    glUniform1fv(u.morphWeight, count, weights);
                    glUniform1i(u.morphVertexCount, p.vertexCount);
                    glActiveTexture(GL_TEXTURE1);
                    glBindTexture(GL_TEXTURE_BUFFER, p.morphTexture);
                }
                // glTF: a doubleSided material is never culled (the shader flips its back faces' normals).
                if (head.cullBackFaces && !mat.doubleSided) glEnable(GL_CULL_FACE);
                else glDisable(GL_CULL_FACE);
                glUniform4fv(u.baseColor, 1, glm::value_ptr(mat.baseColor));
                glUniform1f(u.metallic, mat.metallic);
                glUniform1f(u.roughness, mat.roughness);
                glActiveTexture(GL_TEXTURE2);
                glBindTexture(GL_TEXTURE_2D, mat.baseColorImage >= 0 ? g.textures[mat.baseColorImage] : g.whiteTexture);
                glActiveTexture(GL_TEXTURE0);
                glBindVertexArray(p.vao);
                glDrawElements(GL_TRIANGLES, p.indexCount, GL_UNSIGNED_INT, nullptr);
            }
        }
    }
    glBindVertexArray(0);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_CULL_FACE);
    glUseProgram(0);
}

OffscreenTarget::OffscreenTarget(int width, int height, int samples) : width_(width), height_(height), samples_(samples) {
    GLint maxSamples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    samples_ = std::max(0, std::min(samples, int(maxSamples)));
    glGenFramebuffers(1, &msaaFbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, msaaFbo_);
    glGenRenderbuffers(1, &msaaColor_);
    glBindRenderbuffer(GL_RENDERBUFFER, msaaColor_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaaColor_);
    glGenRenderbuffers(1, &msaaDepth_);
    glBindRenderbuffer(GL_RENDERBUFFER, msaaDepth_);
    // 16-bit depth: the near and far planes hug the head (frameHead), so it resolves well under a
    // millimetre, and llvmpipe's 4x clears and depth tests move half the bytes of 24-bit depth.
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT16, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaaDepth_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("OpenGL: the " + std::to_string(width) + "x" + std::to_string(height) + " multisampled framebuffer is incomplete");
    glGenFramebuffers(1, &resolveFbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, resolveFbo_);
    glGenRenderbuffers(1, &resolveColor_);
    glBindRenderbuffer(GL_RENDERBUFFER, resolveColor_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolveColor_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("OpenGL: the resolve framebuffer is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

OffscreenTarget::~OffscreenTarget() {
    glDeleteFramebuffers(1, &msaaFbo_);
    glDeleteFramebuffers(1, &resolveFbo_);
    glDeleteRenderbuffers(1, &msaaColor_);
    glDeleteRenderbuffers(1, &msaaDepth_);
    glDeleteRenderbuffers(1, &resolveColor_);
}

void OffscreenTarget::begin() {
    glBindFramebuffer(GL_FRAMEBUFFER, msaaFbo_);
    glViewport(0, 0, width_, height_);
}

void OffscreenTarget::begin(const glm::vec3& clearColour) {
    begin();
    clearColour_ = clearColour;
    glDisable(GL_SCISSOR_TEST);
    glClearColor(clearColour.r, clearColour.g, clearColour.b, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

std::vector<uint8_t> OffscreenTarget::finish() {
    std::vector<uint8_t> rgba;
    finish(rgba);
    return rgba;
}

void OffscreenTarget::finish(std::vector<uint8_t>& rgba) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaaFbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo_);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    readBack(rgba);
}

namespace {
// A top-origin region clipped to the target, in GL's bottom-origin coordinates; false if empty.
bool glRegion(const Viewport& r, int width, int height, int& x, int& y, int& w, int& h) {
    const int x0 = std::max(0, r.x), x1 = std::min(width, r.x + r.width);
    const int y0 = std::max(0, r.y), y1 = std::min(height, r.y + r.height);
    if (x1 <= x0 || y1 <= y0) return false;
    x = x0;
    y = height - y1;
    w = x1 - x0;
    h = y1 - y0;
    return true;
}
}  // namespace

void OffscreenTarget::finish(std::vector<uint8_t>& rgba, const std::vector<Viewport>& regions) {
    resolve(regions);
    readBack(rgba);
}

void OffscreenTarget::resolve(const std::vector<Viewport>& regions) {
    // The single-sampled image: background everywhere (a cheap full clear), then each region
    // resolved from the multisampled one (same rectangle on both sides, as a resolve needs).
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo_);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(clearColour_.r, clearColour_.g, clearColour_.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaaFbo_);
    for (const Viewport& r : regions) {
        int x, y, w, h;
        if (!glRegion(r, width_, height_, x, y, w, h)) continue;
        glBlitFramebuffer(x, y, x + w, y + h, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void OffscreenTarget::finishRegions(std::vector<uint8_t>& rgba, const std::vector<Viewport>& regions) {
    rgba.resize(std::size_t(width_) * height_ * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaaFbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo_);
    glDisable(GL_SCISSOR_TEST);
    for (const Viewport& r : regions) {
        int x, y, w, h;
        if (glRegion(r, width_, height_, x, y, w, h)) glBlitFramebuffer(x, y, x + w, y + h, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    for (const Viewport& r : regions) {
        int x, y, w, h;
        if (!glRegion(r, width_, height_, x, y, w, h)) continue;
        const std::size_t row = std::size_t(w) * 4;
        bottomUp_.resize(row * h);
        glReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp_.data());
        // GL's row 0 is the bottom: region row j lands on image row height - 1 - (y + j).
        for (int j = 0; j < h; ++j) std::memcpy(&rgba[(std::size_t(height_ - 1 - (y + j)) * width_ + x) * 4], &bottomUp_[row * j], row);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while rendering");
}

void OffscreenTarget::readBack(std::vector<uint8_t>& rgba) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    const std::size_t row = std::size_t(width_) * 4;
    bottomUp_.resize(row * height_);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp_.data());
    rgba.resize(bottomUp_.size());
    for (int y = 0; y < height_; ++y) std::memcpy(&rgba[row * y], &bottomUp_[row * (height_ - 1 - y)], row);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while rendering");
}

}  // namespace headmotion::render
