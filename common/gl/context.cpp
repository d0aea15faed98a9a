#include "gl/context.h"

#include "core/errors.h"
#include "gl/backends.h"
#include "gl/error.h"
#include "gl/functions.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace aa::gl {

namespace {

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string string_of(const Functions& gl, GLenum name) {
    const GLubyte* s = gl.GetString(name);
    return s ? reinterpret_cast<const char*>(s) : "";
}

// The context whose make_current() ran last on this thread. Switching needs care because
// GLVND short-circuits eglMakeCurrent when its own bookkeeping says the context is already
// current, while OSMesa and Mesa's EGL share one libglapi dispatch: after OSMesaMakeCurrent,
// eglMakeCurrent(same EGL context) would keep the OSMesa dispatch (measured: the viewport of
// the OSMesa context came back). Releasing the previous context first avoids both traps.
thread_local Context* t_current = nullptr;

void APIENTRY on_debug_message(GLenum /*source*/, GLenum type, GLuint id, GLenum /*severity*/,
                               GLsizei length, const GLchar* message, const void* user) {
    auto* ctx = static_cast<Context*>(const_cast<void*>(user));
    std::string text = length >= 0 ? std::string(message, std::size_t(length)) : message;
    ctx->record_debug_message(type, id, text);
}

} // namespace

Backend parse_backend(const std::string& name) {
    const std::string n = lower(name);
    if (n == "osmesa") return Backend::OSMesa;
    if (n == "egl") return Backend::EGL;
    throw BadInput("--backend: unknown backend '" + name + "' (expected osmesa or egl)");
}

std::string to_string(Backend backend) {
    return backend == Backend::OSMesa ? "osmesa" : "egl";
}

bool backend_compiled_in(Backend backend) {
#if AA_HAVE_OSMESA
    (void)backend;
    return true;
#else
    return backend == Backend::EGL;
#endif
}

std::string error_name(GLenum error) {
    switch (error) {
    case GL_NO_ERROR:
        return "GL_NO_ERROR";
    case GL_INVALID_ENUM:
        return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
        return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
        return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
        return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
        return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
        return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
        return "GL_STACK_UNDERFLOW";
    case GL_CONTEXT_LOST:
        return "GL_CONTEXT_LOST";
    default: {
        char buf[32];
        std::snprintf(buf, sizeof buf, "GL error 0x%04X", unsigned(error));
        return buf;
    }
    }
}

std::string describe(const std::source_location& loc) {
    std::string file = loc.file_name();
    // Keep the path from the suite's top folders on, so messages do not depend on the checkout.
    for (const char* top : {"/common/", "/tools/", "/tests/", "/samples/"}) {
        auto at = file.rfind(top);
        if (at != std::string::npos) {
            file = file.substr(at + 1);
            break;
        }
    }
    return file + ":" + std::to_string(loc.line()) + " (" + loc.function_name() + ")";
}

Context::Context(Backend backend, int width, int height)
    : backend_(backend), width_(width), height_(height), gl_(std::make_unique<Functions>()) {}

Context::~Context() = default;

Context* Context::current() {
    return t_current;
}

void Context::make_current() {
    if (t_current == this) return;
    if (t_current) t_current->do_release();
    t_current = nullptr;
    do_make_current();
    t_current = this;
}

void Context::release_if_current() {
    if (t_current == this) {
        do_release();
        t_current = nullptr;
    }
}

void Context::initialise(void* (*getproc)(const char*)) {
    std::vector<std::string> missing;
    auto load = [&](auto& slot, const char* name, bool required) {
        slot = reinterpret_cast<std::remove_reference_t<decltype(slot)>>(
            getproc((std::string("gl") + name).c_str()));
        if (!slot && required) missing.push_back(std::string("gl") + name);
    };
#define AA_GL_LOAD_REQUIRED(type, name) load(gl_->name, #name, true);
#define AA_GL_LOAD_OPTIONAL(type, name) load(gl_->name, #name, false);
    AA_GL_FUNCTIONS(AA_GL_LOAD_REQUIRED)
    AA_GL_OPTIONAL_FUNCTIONS(AA_GL_LOAD_OPTIONAL)
#undef AA_GL_LOAD_REQUIRED
#undef AA_GL_LOAD_OPTIONAL
    if (!missing.empty())
        throw Unavailable(to_string(backend_) + ": GL entry point " + missing.front() +
                          " not found (" + std::to_string(missing.size()) + " missing)");

    const Functions& gl = *gl_;
    renderer_ = string_of(gl, GL_RENDERER);
    version_ = string_of(gl, GL_VERSION);
    vendor_ = string_of(gl, GL_VENDOR);
    if (renderer_.empty() || version_.empty())
        throw Unavailable(to_string(backend_) +
                          ": glGetString returned nothing: the context is not current");
    // Mesa picks its software driver by GALLIUM_DRIVER, and falls back to another one without a
    // word when the asked one cannot start: a run (or a test of the driver matrix) that asked
    // for softpipe must not measure llvmpipe and say softpipe.
    if (const char* asked = std::getenv("GALLIUM_DRIVER"); asked && *asked &&
        renderer_.find(asked) == std::string::npos)
        throw Unavailable(to_string(backend_) + ": GALLIUM_DRIVER=" + one_line(asked, 40) +
                          " was asked, the context's renderer is '" + renderer_ + "'");
    // GL_MAJOR_VERSION exists from 3.0; parse the string so older contexts get a clear message.
    if (std::sscanf(version_.c_str(), "%d.%d", &major_, &minor_) != 2)
        throw Unavailable(to_string(backend_) + ": cannot parse GL_VERSION '" + version_ + "'");
    if (!gl_at_least(3, 3))
        throw Unavailable(to_string(backend_) + ": GL " + version_ +
                          " is older than 3.3, which the shaders need");
    glsl_version_ = string_of(gl, GL_SHADING_LANGUAGE_VERSION);
    GLint n = 0;
    gl.GetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; ++i)
        extensions_.push_back(
            reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, GLuint(i))));

    // Synchronous debug output: the callback runs inside the failing call, so check() can name
    // the exact call. Only errors are kept: performance notes would flood the log.
    if ((gl_at_least(4, 3) || has_extension("GL_KHR_debug")) && gl.DebugMessageCallback &&
        gl.DebugMessageControl) {
        gl.Enable(GL_DEBUG_OUTPUT);
        gl.Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        gl.DebugMessageCallback(on_debug_message, this);
        gl.DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_FALSE);
        gl.DebugMessageControl(GL_DONT_CARE, GL_DEBUG_TYPE_ERROR, GL_DONT_CARE, 0, nullptr,
                               GL_TRUE);
        debug_output_ = true;
    }
    while (gl.GetError() != GL_NO_ERROR) {
    } // the setup above must not leave flags for the first check() of the caller
    debug_messages_.clear();
}

bool Context::has_extension(const std::string& name) const {
    return std::find(extensions_.begin(), extensions_.end(), name) != extensions_.end();
}

int Context::get_integer(unsigned pname) const {
    GLint v = 0;
    gl_->GetIntegerv(pname, &v);
    return v;
}

bool Context::is_llvmpipe() const {
    return renderer_.find("llvmpipe") != std::string::npos;
}

void Context::bind_default_framebuffer() {
    make_current();
    gl_->BindFramebuffer(GL_FRAMEBUFFER, default_fbo_);
    gl_->Viewport(0, 0, width_, height_);
    check();
}

void Context::record_debug_message(unsigned type, unsigned /*id*/, const std::string& message) {
    if (type != GL_DEBUG_TYPE_ERROR) return;
    if (debug_messages_.size() < 8) debug_messages_.push_back(message);
}

void Context::check(std::source_location where) {
    make_current();
    GLenum first = gl_->GetError();
    if (first == GL_NO_ERROR) {
        debug_messages_.clear();
        return;
    }
    std::string others;
    for (int i = 0; i < 8; ++i) { // a lost context may return errors forever: bound the loop
        GLenum e = gl_->GetError();
        if (e == GL_NO_ERROR) break;
        if (!others.empty()) others += ", ";
        others += error_name(e);
    }
    std::string detail;
    for (const auto& m : debug_messages_) {
        if (!detail.empty()) detail += "; ";
        detail += m;
    }
    if (!others.empty()) detail += detail.empty() ? "also " + others : " (also " + others + ")";
    debug_messages_.clear();
    throw GLError(first, error_name(first), describe(where), detail);
}

std::string Context::take_error() {
    make_current();
    const GLenum first = gl_->GetError();
    for (int i = 0; i < 8 && gl_->GetError() != GL_NO_ERROR; ++i) {
    }
    debug_messages_.clear();
    return first == GL_NO_ERROR ? "" : error_name(first);
}

std::unique_ptr<Context> create_context(const ContextConfig& config) {
    if (config.width < 1 || config.height < 1)
        throw Unavailable(to_string(config.backend) + ": context size " +
                          std::to_string(config.width) + "x" + std::to_string(config.height) +
                          " is empty");
    if (config.backend == Backend::OSMesa) {
#if AA_HAVE_OSMESA
        return detail::create_osmesa_context(config);
#else
        throw Unavailable("osmesa: this build has no OSMesa (not found at configure time; Mesa "
                          ">= 25.1 removed it): use --backend egl");
#endif
    }
    return detail::create_egl_context(config);
}

} // namespace aa::gl
