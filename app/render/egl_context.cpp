#include "gl.h"  // first: it must precede any other GL header

#include "egl_context.h"

#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#define EGL_NO_X11 1  // headless: eglplatform.h need not pull in Xlib
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include "gl_loader.h"
#include "renderer.h"

namespace headmotion::render {

namespace {

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

std::string eglErrorName(EGLint e) {
    switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(e);
    }
}

// The displays to try, best first: each EGL device (hardware before Mesa's software device),
// then Mesa's surfaceless platform. `tried` says what was there, for the error message.
std::vector<std::pair<EGLDisplay, std::string>> candidateDisplays(std::string& tried) {
    std::vector<std::pair<EGLDisplay, std::string>> displays;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client) {
        tried = "no EGL client extensions (" + eglErrorName(eglGetError()) + ")";
        return displays;
    }
    if (hasExtension(client, "EGL_EXT_device_enumeration") && hasExtension(client, "EGL_EXT_platform_device")) {
        auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
        EGLint count = 0;
        if (queryDevices && queryDevices(0, nullptr, &count) && count > 0) {
            std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
            queryDevices(count, devices.data(), &count);
            devices.resize(std::size_t(count));
            std::vector<std::pair<EGLDisplay, std::string>> software;
            for (std::size_t i = 0; i < devices.size(); ++i) {
                const char* ext = queryDeviceString ? queryDeviceString(devices[i], EGL_EXTENSIONS) : nullptr;
                EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                if (d == EGL_NO_DISPLAY) continue;
                std::pair<EGLDisplay, std::string> entry{d, "EGL device " + std::to_string(i)};
                (hasExtension(ext, "EGL_MESA_device_software") ? software : displays).push_back(entry);
            }
            displays.insert(displays.end(), software.begin(), software.end());
        }
        tried = std::to_string(count) + " EGL device(s)";
    } else {
        tried = "no EGL device enumeration";
    }
    if (hasExtension(client, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (d != EGL_NO_DISPLAY) displays.push_back({d, "the surfaceless platform"});
        tried += ", the surfaceless platform";
    } else {
        tried += ", no surfaceless platform";
    }
    return displays;
}

// A current 3.3 core context on `display`, or EGL_NO_CONTEXT with `why` set (the display is
// then terminated).
EGLContext makeCurrentContext(EGLDisplay display, std::string& why) {
    auto fail = [&](const std::string& what) {
        why = what + " (" + eglErrorName(eglGetError()) + ")";
        eglTerminate(display);
        return EGL_NO_CONTEXT;
    };
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) return fail("eglInitialize failed");
    if (!eglBindAPI(EGL_OPENGL_API)) return fail("no desktop OpenGL");
    // Surfaceless (EGL_KHR_surfaceless_context): a pbuffer config only names the context's
    // format; without any, a config-less context where the display allows one.
    const EGLint configAttribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(display, configAttribs, &config, 1, &configs) || configs < 1) {
        if (!hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context")) return fail("no OpenGL config");
        config = EGL_NO_CONFIG_KHR;
    }
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
    if (context == EGL_NO_CONTEXT) return fail("no OpenGL 3.3 core context");
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
        why = "cannot make the context current without a surface (" + eglErrorName(eglGetError()) + ")";
        eglDestroyContext(display, context);
        eglTerminate(display);
        return EGL_NO_CONTEXT;
    }
    return context;
}

// The display stays initialised until the process exits (a later context reuses it):
// eglTerminate would unload Mesa's driver, and LeakSanitizer could then name no library for the
// allocations the driver keeps until exit.
void destroy(EGLDisplay display, EGLContext context) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    eglReleaseThread();
}

}  // namespace

EglContext::EglContext() {
    std::string tried;
    const auto displays = candidateDisplays(tried);
    if (displays.empty()) throw std::runtime_error("EGL: no display to draw on (" + tried + ")");
    std::string why;
    for (const auto& [display, name] : displays) {
        std::string failed;
        EGLContext context = makeCurrentContext(display, failed);
        if (context == EGL_NO_CONTEXT) {
            if (why.empty()) why = name + ": " + failed;  // the best candidate's reason
            continue;
        }
        display_ = display;
        context_ = context;
        break;
    }
    if (!context_) throw std::runtime_error("EGL: " + why);
    try {
        loadGl(eglGetProcAddress, "EGL");
    } catch (...) {
        destroy(display_, context_);
        throw;
    }
    renderer_ = glRenderer();
}

EglContext::~EglContext() {
    if (context_) destroy(display_, context_);
}

}  // namespace headmotion::render
