// The OpenGL header for every GL source of the project (app/render, app/gui, Dear ImGui's OpenGL3
// backend in build/headmotion). GL calls keep their names, but each is a macro for a pointer in
// one process-wide table, glFunctions, that the context's maker fills with loadGl (gl_loader.h)
// from the context's own proc-address function: OSMesaGetProcAddress, eglGetProcAddress or
// glfwGetProcAddress. No GL library is linked for these calls, so one executable can hold
// OSMesa and EGL (glvnd, which dispatches to any vendor's driver, NVIDIA's too).
//
// The table holds exactly the functions the project calls; a GL function missing from it does
// not compile (glcorearb.h declares no prototypes). Include this before any other GL header: it
// stands in for <GL/gl.h> and <GL/glext.h> (GL 4.6 core names) and makes later includes of those
// do nothing.
#pragma once
#if defined(__gl_h_) || defined(__glext_h_) || defined(__gl_glcorearb_h_)
#error "app/render/gl.h must be the first OpenGL header of a source file"
#endif
#undef GL_GLEXT_PROTOTYPES  // typedefs only: a call outside the table must not link to a GL library
#include <GL/glcorearb.h>
// Any <GL/gl.h> or <GL/glext.h> after this one (GLFW's, OSMesa's) would declare prototypes the
// macros below rename.
#define __gl_h_ 1
#define __glext_h_ 1

// X(pointer type, name without the gl prefix), one per function the project calls.
#define HEADMOTION_GL_FUNCTIONS(X) \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture) \
    X(PFNGLATTACHSHADERPROC, AttachShader) \
    X(PFNGLBINDBUFFERPROC, BindBuffer) \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer) \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) \
    X(PFNGLBINDSAMPLERPROC, BindSampler) \
    X(PFNGLBINDTEXTUREPROC, BindTexture) \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) \
    X(PFNGLBLENDEQUATIONPROC, BlendEquation) \
    X(PFNGLBLENDEQUATIONSEPARATEPROC, BlendEquationSeparate) \
    X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate) \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer) \
    X(PFNGLBUFFERDATAPROC, BufferData) \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData) \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) \
    X(PFNGLCLEARPROC, Clear) \
    X(PFNGLCLEARCOLORPROC, ClearColor) \
    X(PFNGLCLEARDEPTHPROC, ClearDepth) \
    X(PFNGLCOMPILESHADERPROC, CompileShader) \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram) \
    X(PFNGLCREATESHADERPROC, CreateShader) \
    X(PFNGLCULLFACEPROC, CullFace) \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers) \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers) \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram) \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers) \
    X(PFNGLDELETESHADERPROC, DeleteShader) \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures) \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) \
    X(PFNGLDEPTHFUNCPROC, DepthFunc) \
    X(PFNGLDETACHSHADERPROC, DetachShader) \
    X(PFNGLDISABLEPROC, Disable) \
    X(PFNGLDRAWELEMENTSPROC, DrawElements) \
    X(PFNGLDRAWELEMENTSBASEVERTEXPROC, DrawElementsBaseVertex) \
    X(PFNGLENABLEPROC, Enable) \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) \
    X(PFNGLFINISHPROC, Finish) \
    X(PFNGLFLUSHPROC, Flush) \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer) \
    X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D) \
    X(PFNGLFRONTFACEPROC, FrontFace) \
    X(PFNGLGENBUFFERSPROC, GenBuffers) \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) \
    X(PFNGLGENTEXTURESPROC, GenTextures) \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) \
    X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap) \
    X(PFNGLGETATTRIBLOCATIONPROC, GetAttribLocation) \
    X(PFNGLGETERRORPROC, GetError) \
    X(PFNGLGETINTEGERVPROC, GetIntegerv) \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog) \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv) \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) \
    X(PFNGLGETSHADERIVPROC, GetShaderiv) \
    X(PFNGLGETSTRINGPROC, GetString) \
    X(PFNGLGETSTRINGIPROC, GetStringi) \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) \
    X(PFNGLISENABLEDPROC, IsEnabled) \
    X(PFNGLLINKPROGRAMPROC, LinkProgram) \
    X(PFNGLPIXELSTOREIPROC, PixelStorei) \
    X(PFNGLPOLYGONMODEPROC, PolygonMode) \
    X(PFNGLREADBUFFERPROC, ReadBuffer) \
    X(PFNGLREADPIXELSPROC, ReadPixels) \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage) \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
    X(PFNGLSCISSORPROC, Scissor) \
    X(PFNGLSHADERSOURCEPROC, ShaderSource) \
    X(PFNGLTEXBUFFERPROC, TexBuffer) \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D) \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D) \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri) \
    X(PFNGLUNIFORM1FPROC, Uniform1f) \
    X(PFNGLUNIFORM1FVPROC, Uniform1fv) \
    X(PFNGLUNIFORM1IPROC, Uniform1i) \
    X(PFNGLUNIFORM1IVPROC, Uniform1iv) \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv) \
    X(PFNGLUNIFORM4FVPROC, Uniform4fv) \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv) \
    X(PFNGLUSEPROGRAMPROC, UseProgram) \
    X(PFNGLVERTEXATTRIB2FPROC, VertexAttrib2f) \
    X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer) \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer) \
    X(PFNGLVIEWPORTPROC, Viewport)

namespace headmotion::render {

struct GlFunctions {
#define HEADMOTION_GL_MEMBER(type, name) type name = nullptr;
    HEADMOTION_GL_FUNCTIONS(HEADMOTION_GL_MEMBER)
#undef HEADMOTION_GL_MEMBER
};

// Filled by loadGl when a context is made; every context of the process shares it (the
// pointers dispatch to the thread's current context).
extern GlFunctions glFunctions;

}  // namespace headmotion::render

#define glActiveTexture ::headmotion::render::glFunctions.ActiveTexture
#define glAttachShader ::headmotion::render::glFunctions.AttachShader
#define glBindBuffer ::headmotion::render::glFunctions.BindBuffer
#define glBindFramebuffer ::headmotion::render::glFunctions.BindFramebuffer
#define glBindRenderbuffer ::headmotion::render::glFunctions.BindRenderbuffer
#define glBindSampler ::headmotion::render::glFunctions.BindSampler
#define glBindTexture ::headmotion::render::glFunctions.BindTexture
#define glBindVertexArray ::headmotion::render::glFunctions.BindVertexArray
#define glBlendEquation ::headmotion::render::glFunctions.BlendEquation
#define glBlendEquationSeparate ::headmotion::render::glFunctions.BlendEquationSeparate
#define glBlendFuncSeparate ::headmotion::render::glFunctions.BlendFuncSeparate
#define glBlitFramebuffer ::headmotion::render::glFunctions.BlitFramebuffer
#define glBufferData ::headmotion::render::glFunctions.BufferData
#define glBufferSubData ::headmotion::render::glFunctions.BufferSubData
#define glCheckFramebufferStatus ::headmotion::render::glFunctions.CheckFramebufferStatus
#define glClear ::headmotion::render::glFunctions.Clear
#define glClearColor ::headmotion::render::glFunctions.ClearColor
#define glClearDepth ::headmotion::render::glFunctions.ClearDepth
#define glCompileShader ::headmotion::render::glFunctions.CompileShader
#define glCreateProgram ::headmotion::render::glFunctions.CreateProgram
#define glCreateShader ::headmotion::render::glFunctions.CreateShader
#define glCullFace ::headmotion::render::glFunctions.CullFace
#define glDeleteBuffers ::headmotion::render::glFunctions.DeleteBuffers
#define glDeleteFramebuffers ::headmotion::render::glFunctions.DeleteFramebuffers
#define glDeleteProgram ::headmotion::render::glFunctions.DeleteProgram
#define glDeleteRenderbuffers ::headmotion::render::glFunctions.DeleteRenderbuffers
#define glDeleteShader ::headmotion::render::glFunctions.DeleteShader
#define glDeleteTextures ::headmotion::render::glFunctions.DeleteTextures
#define glDeleteVertexArrays ::headmotion::render::glFunctions.DeleteVertexArrays
#define glDepthFunc ::headmotion::render::glFunctions.DepthFunc
#define glDetachShader ::headmotion::render::glFunctions.DetachShader
#define glDisable ::headmotion::render::glFunctions.Disable
#define glDrawElements ::headmotion::render::glFunctions.DrawElements
#define glDrawElementsBaseVertex ::headmotion::render::glFunctions.DrawElementsBaseVertex
#define glEnable ::headmotion::render::glFunctions.Enable
#define glEnableVertexAttribArray ::headmotion::render::glFunctions.EnableVertexAttribArray
#define glFinish ::headmotion::render::glFunctions.Finish
#define glFlush ::headmotion::render::glFunctions.Flush
#define glFramebufferRenderbuffer ::headmotion::render::glFunctions.FramebufferRenderbuffer
#define glFramebufferTexture2D ::headmotion::render::glFunctions.FramebufferTexture2D
#define glFrontFace ::headmotion::render::glFunctions.FrontFace
#define glGenBuffers ::headmotion::render::glFunctions.GenBuffers
#define glGenFramebuffers ::headmotion::render::glFunctions.GenFramebuffers
#define glGenRenderbuffers ::headmotion::render::glFunctions.GenRenderbuffers
#define glGenTextures ::headmotion::render::glFunctions.GenTextures
#define glGenVertexArrays ::headmotion::render::glFunctions.GenVertexArrays
#define glGenerateMipmap ::headmotion::render::glFunctions.GenerateMipmap
#define glGetAttribLocation ::headmotion::render::glFunctions.GetAttribLocation
#define glGetError ::headmotion::render::glFunctions.GetError
#define glGetIntegerv ::headmotion::render::glFunctions.GetIntegerv
#define glGetProgramInfoLog ::headmotion::render::glFunctions.GetProgramInfoLog
#define glGetProgramiv ::headmotion::render::glFunctions.GetProgramiv
#define glGetShaderInfoLog ::headmotion::render::glFunctions.GetShaderInfoLog
#define glGetShaderiv ::headmotion::render::glFunctions.GetShaderiv
#define glGetString ::headmotion::render::glFunctions.GetString
#define glGetStringi ::headmotion::render::glFunctions.GetStringi
#define glGetUniformLocation ::headmotion::render::glFunctions.GetUniformLocation
#define glIsEnabled ::headmotion::render::glFunctions.IsEnabled
#define glLinkProgram ::headmotion::render::glFunctions.LinkProgram
#define glPixelStorei ::headmotion::render::glFunctions.PixelStorei
#define glPolygonMode ::headmotion::render::glFunctions.PolygonMode
#define glReadBuffer ::headmotion::render::glFunctions.ReadBuffer
#define glReadPixels ::headmotion::render::glFunctions.ReadPixels
#define glRenderbufferStorage ::headmotion::render::glFunctions.RenderbufferStorage
#define glRenderbufferStorageMultisample ::headmotion::render::glFunctions.RenderbufferStorageMultisample
#define glScissor ::headmotion::render::glFunctions.Scissor
#define glShaderSource ::headmotion::render::glFunctions.ShaderSource
#define glTexBuffer ::headmotion::render::glFunctions.TexBuffer
#define glTexImage2D ::headmotion::render::glFunctions.TexImage2D
#define glTexSubImage2D ::headmotion::render::glFunctions.TexSubImage2D
#define glTexParameteri ::headmotion::render::glFunctions.TexParameteri
#define glUniform1f ::headmotion::render::glFunctions.Uniform1f
#define glUniform1fv ::headmotion::render::glFunctions.Uniform1fv
#define glUniform1i ::headmotion::render::glFunctions.Uniform1i
#define glUniform1iv ::headmotion::render::glFunctions.Uniform1iv
#define glUniform3fv ::headmotion::render::glFunctions.Uniform3fv
#define glUniform4fv ::headmotion::render::glFunctions.Uniform4fv
#define glUniformMatrix4fv ::headmotion::render::glFunctions.UniformMatrix4fv
#define glUseProgram ::headmotion::render::glFunctions.UseProgram
#define glVertexAttrib2f ::headmotion::render::glFunctions.VertexAttrib2f
#define glVertexAttribIPointer ::headmotion::render::glFunctions.VertexAttribIPointer
#define glVertexAttribPointer ::headmotion::render::glFunctions.VertexAttribPointer
#define glViewport ::headmotion::render::glFunctions.Viewport
