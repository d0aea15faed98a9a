// The EGL backend: a no-config, surfaceless, compatibility-profile desktop GL context on
// the device platform (GPUs) or Mesa's surfaceless platform (llvmpipe), rendering into an
// internal FBO that plays the default framebuffer.
#include "core/errors.h"
#include "gl/backends.h"
#include "gl/functions.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace aa::gl {

namespace {

std::string egl_error_name(EGLint e) {
    switch (e) {
    case EGL_SUCCESS:
        return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
        return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
        return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
        return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
        return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
        return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
        return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
        return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
        return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
        return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
        return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
        return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
        return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
        return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
        return "EGL_CONTEXT_LOST";
    default:
        return "EGL error " + std::to_string(e);
    }
}

std::string last_egl_error() {
    return egl_error_name(eglGetError());
}

bool has_word(const char* list, const char* word) {
    if (!list) return false;
    const std::size_t n = std::strlen(word);
    for (const char* p = list; (p = std::strstr(p, word)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

const char* client_extensions() {
    // NULL (with EGL_BAD_DISPLAY) when the library has no client extensions at all.
    const char* s = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!s) eglGetError();
    return s;
}

template <class F> F egl_proc(const char* name) {
    return reinterpret_cast<F>(eglGetProcAddress(name));
}

struct Device {
    EglDeviceInfo info;
    EGLDeviceEXT handle = EGL_NO_DEVICE_EXT;
};

std::vector<Device> query_devices() {
    const char* ext = client_extensions();
    if (!(has_word(ext, "EGL_EXT_device_enumeration") || has_word(ext, "EGL_EXT_device_base")))
        return {};
    auto query_devices_fn = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    auto query_string = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    if (!query_devices_fn || !query_string) return {};
    EGLint count = 0;
    if (!query_devices_fn(0, nullptr, &count) || count <= 0) return {};
    std::vector<EGLDeviceEXT> handles(static_cast<std::size_t>(count));
    if (!query_devices_fn(count, handles.data(), &count)) return {};
    std::vector<Device> out;
    for (EGLint i = 0; i < count; ++i) {
        Device d;
        d.handle = handles[std::size_t(i)];
        d.info.index = int(i);
        const char* dext = query_string(d.handle, EGL_EXTENSIONS);
        d.info.extensions = dext ? dext : "";
        d.info.software = has_word(dext, "EGL_MESA_device_software");
        std::string name;
        auto add = [&](const char* s) {
            if (!s || !*s) return;
            if (!name.empty()) name += ' ';
            name += s;
        };
        if (has_word(dext, "EGL_EXT_device_query_name")) {
            add(query_string(d.handle, EGL_VENDOR));
            add(query_string(d.handle, EGL_RENDERER_EXT));
        }
        if (has_word(dext, "EGL_EXT_device_drm")) {
            const char* node = has_word(dext, "EGL_EXT_device_drm_render_node")
                                   ? query_string(d.handle, EGL_DRM_RENDER_NODE_FILE_EXT)
                                   : nullptr;
            add(node ? node : query_string(d.handle, EGL_DRM_DEVICE_FILE_EXT));
        }
        if (d.info.software) add("software");
        if (name.empty()) name = "device " + std::to_string(i);
        d.info.name = name;
        eglGetError(); // a string a device lacks leaves EGL_BAD_PARAMETER behind
        out.push_back(std::move(d));
    }
    return out;
}

// One way to reach a display: a device on the device platform, or Mesa surfaceless.
struct Candidate {
    EGLenum platform = EGL_PLATFORM_SURFACELESS_MESA;
    void* native = EGL_DEFAULT_DISPLAY;
    std::string label;
};

std::string device_list_text(const std::vector<Device>& devices) {
    if (devices.empty()) return "no EGL devices are enumerable";
    std::string s = "devices:";
    for (const auto& d : devices)
        s += " " + std::to_string(d.info.index) + ": " + d.info.name + ";";
    s.pop_back();
    return s;
}

Candidate device_candidate(const Device& d) {
    return {EGL_PLATFORM_DEVICE_EXT, d.handle,
            "EGL device " + std::to_string(d.info.index) + " (" + d.info.name + ")"};
}

Candidate surfaceless_candidate() {
    return {EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "surfaceless (Mesa)"};
}

// The displays to try, best first, for the --device value.
std::vector<Candidate> candidates_for(const std::string& wanted) {
    const char* ext = client_extensions();
    const bool device_platform = has_word(ext, "EGL_EXT_platform_device");
    const bool surfaceless = has_word(ext, "EGL_MESA_platform_surfaceless");
    const std::vector<Device> devices = device_platform ? query_devices() : std::vector<Device>{};

    if (lower(wanted) == "surfaceless") {
        if (!surfaceless) throw Unavailable("egl: EGL_MESA_platform_surfaceless is not supported");
        return {surfaceless_candidate()};
    }
    if (!wanted.empty()) {
        if (!device_platform)
            throw Unavailable("egl: --device " + wanted +
                              ": EGL_EXT_platform_device is not supported");
        const bool numeric = std::all_of(wanted.begin(), wanted.end(),
                                         [](char c) { return std::isdigit(uint8_t(c)); });
        for (const auto& d : devices) {
            const bool match = numeric
                                   ? std::to_string(d.info.index) == wanted
                                   : lower(d.info.name).find(lower(wanted)) != std::string::npos;
            if (match) return {device_candidate(d)};
        }
        throw Unavailable("egl: no EGL device matches '" + wanted + "' (" +
                          device_list_text(devices) + ")");
    }
    std::vector<Candidate> out;
    // GALLIUM_DRIVER names one of Mesa's drivers (llvmpipe, softpipe): a hardware device would
    // ignore it, so Mesa's platform comes first (the context then checks its renderer).
    const char* mesa_driver = std::getenv("GALLIUM_DRIVER");
    if (surfaceless && mesa_driver && *mesa_driver) out.push_back(surfaceless_candidate());
    for (const auto& d : devices)
        if (!d.info.software) out.push_back(device_candidate(d));
    if (surfaceless && !(mesa_driver && *mesa_driver)) out.push_back(surfaceless_candidate());
    for (const auto& d : devices)
        if (d.info.software) out.push_back(device_candidate(d));
    return out;
}

void* egl_get_proc(const char* name) {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
}

class EglBackendContext final : public Context {
  public:
    EglBackendContext(const ContextConfig& config, const Candidate& where, std::string notes)
        : Context(Backend::EGL, config.width, config.height) {
        set_device_notes(std::move(notes));
        open_display(where);
        try {
            create_egl_context();
            make_current();
            initialise(egl_get_proc);
            create_default_framebuffer();
            set_device_name(where.label);
        } catch (...) {
            destroy();
            throw;
        }
    }
    ~EglBackendContext() override { destroy(); }

  protected:
    void do_make_current() override {
        if (!eglMakeCurrent(display_, surface_, surface_, context_))
            throw Unavailable("egl: eglMakeCurrent failed: " + last_egl_error());
    }
    void do_release() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }

  private:
    void open_display(const Candidate& where) {
        auto get_platform_display =
            egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
        if (!get_platform_display)
            throw Unavailable(
                "egl: eglGetPlatformDisplayEXT is missing (no EGL_EXT_platform_base)");
        display_ = get_platform_display(where.platform, where.native, nullptr);
        if (display_ == EGL_NO_DISPLAY)
            throw Unavailable("egl: " + where.label + ": no display (" + last_egl_error() + ")");
        // Displays stay initialised for the life of the process: one EGLDisplay is shared by
        // every context on the same platform/device, and eglTerminate would destroy them all.
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display_, &major, &minor))
            throw Unavailable("egl: " + where.label + ": eglInitialize failed (" +
                              last_egl_error() + ")");
        egl_15_ = major > 1 || (major == 1 && minor >= 5);
    }

    void create_egl_context() {
        const char* dext = eglQueryString(display_, EGL_EXTENSIONS);
        const char* apis = eglQueryString(display_, EGL_CLIENT_APIS);
        if (!has_word(apis, "OpenGL") || !eglBindAPI(EGL_OPENGL_API))
            throw Unavailable(
                std::string("egl: the display offers no desktop OpenGL (client APIs: ") +
                (apis ? apis : "none") + ")");
        const bool no_config = has_word(dext, "EGL_KHR_no_config_context") ||
                               has_word(dext, "EGL_MESA_configless_context");
        const bool surfaceless = has_word(dext, "EGL_KHR_surfaceless_context");
        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!no_config || !surfaceless) {
            // Fallback for drivers without no-config or surfaceless contexts: any GL-renderable
            // pbuffer config, and a 1x1 pbuffer that is never drawn to (the FBO is).
            const EGLint want[] = {EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_NONE};
            EGLint n = 0;
            if (!eglChooseConfig(display_, want, &config, 1, &n) || n < 1)
                throw Unavailable("egl: no pbuffer config with desktop OpenGL (" +
                                  last_egl_error() + ")");
        }
        const bool create_context_ext = egl_15_ || has_word(dext, "EGL_KHR_create_context");
        // Ask for 3.3 compatibility; drivers return their newest compatible version (4.5 here).
        const EGLint compat[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 3,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 3,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
                                 EGL_NONE};
        if (create_context_ext)
            context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, compat);
        if (context_ == EGL_NO_CONTEXT) // e.g. EGL 1.4 without KHR_create_context
            context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
        if (context_ == EGL_NO_CONTEXT)
            throw Unavailable("egl: eglCreateContext failed (" + last_egl_error() + ")");
        if (!surfaceless) {
            const EGLint size[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
            surface_ = eglCreatePbufferSurface(display_, config, size);
            if (surface_ == EGL_NO_SURFACE)
                throw Unavailable("egl: eglCreatePbufferSurface failed (" + last_egl_error() + ")");
        }
    }

    // No window buffer: an RGBA8 + depth24/stencil8 FBO of the context's size is the default.
    void create_default_framebuffer() {
        const Functions& f = gl();
        const int max_size = get_integer(GL_MAX_RENDERBUFFER_SIZE);
        if (width() > max_size || height() > max_size)
            throw Unavailable("egl: " + std::to_string(width()) + "x" + std::to_string(height()) +
                              " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_size));
        f.GenRenderbuffers(2, renderbuffers_);
        f.BindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[0]);
        f.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width(), height());
        f.BindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[1]);
        f.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH24_STENCIL8, width(),
                                         height());
        f.BindRenderbuffer(GL_RENDERBUFFER, 0);
        f.GenFramebuffers(1, &fbo_);
        f.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
        f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  renderbuffers_[0]);
        f.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                  renderbuffers_[1]);
        const GLenum status = f.CheckFramebufferStatus(GL_FRAMEBUFFER);
        check();
        if (status != GL_FRAMEBUFFER_COMPLETE) {
            char hex[16];
            std::snprintf(hex, sizeof hex, "0x%04X", unsigned(status));
            throw Unavailable(std::string("egl: the default framebuffer's FBO is incomplete (") +
                              hex + ")");
        }
        set_default_framebuffer(fbo_);
        f.Viewport(0, 0, width(), height());
        check();
    }

    void destroy() {
        if (context_ != EGL_NO_CONTEXT && fbo_) {
            try {
                make_current();
                gl().DeleteFramebuffers(1, &fbo_);
                gl().DeleteRenderbuffers(2, renderbuffers_);
            } catch (...) { // a destructor must not throw; the context goes anyway
            }
            fbo_ = 0;
        }
        release_if_current();
        if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
        if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
        context_ = EGL_NO_CONTEXT;
        surface_ = EGL_NO_SURFACE;
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    EGLSurface surface_ = EGL_NO_SURFACE;
    bool egl_15_ = false;
    GLuint fbo_ = 0;
    GLuint renderbuffers_[2] = {0, 0};
};

} // namespace

std::vector<EglDeviceInfo> list_egl_devices() {
    std::vector<EglDeviceInfo> out;
    if (!has_word(client_extensions(), "EGL_EXT_platform_device")) return out;
    for (auto& d : query_devices())
        out.push_back(d.info);
    return out;
}

namespace detail {

std::unique_ptr<Context> create_egl_context(const ContextConfig& config) {
    const std::vector<Candidate> candidates = candidates_for(config.device);
    if (candidates.empty())
        throw Unavailable("egl: no EGL device and no Mesa surfaceless platform");
    std::string reasons;
    for (const auto& c : candidates) {
        try {
            return std::make_unique<EglBackendContext>(config, c, reasons);
        } catch (const Unavailable& e) {
            if (!reasons.empty()) reasons += "; ";
            reasons += e.what();
        }
    }
    throw Unavailable(reasons);
}

} // namespace detail

} // namespace aa::gl
