// The OSMesa backend: Mesa's off-screen context rendering into client memory.
// Compiled only when pkg-config found osmesa (AA_HAVE_OSMESA); Mesa >= 25.1 has none.
// This file includes <GL/osmesa.h> (hence <GL/gl.h>) and therefore not gl/functions.h.
//
// libOSMesa is opened when the first OSMesa context is made, not linked: it pulls in LLVM,
// whose ~420,000 relocations cost ~80 ms CPU before main() in every program that linked it,
// --help included (measured with LD_DEBUG=statistics; the start-up goal is 30 ms). A
// machine whose Mesa has no OSMesa any more (>= 25.1) then gets a SKIP, not a loader error.
#include "gl/backends.h"

#include "core/errors.h"

#include <GL/osmesa.h>
#include <dlfcn.h>
#include <vector>

#ifndef AA_OSMESA_LIBRARY
#define AA_OSMESA_LIBRARY "libOSMesa.so.8"
#endif

namespace aa::gl::detail {

namespace {

// The five OSMesa calls the backend makes, looked up once.
struct OSMesaApi {
    decltype(&OSMesaCreateContextExt) create_context_ext = nullptr;
    decltype(&OSMesaDestroyContext) destroy_context = nullptr;
    decltype(&OSMesaMakeCurrent) make_current = nullptr;
    decltype(&OSMesaPixelStore) pixel_store = nullptr;
    decltype(&OSMesaGetProcAddress) get_proc_address = nullptr;
};

template <class F> void resolve(void* lib, F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(lib, name));
    if (!f) throw Unavailable(std::string("osmesa: ") + AA_OSMESA_LIBRARY + " has no " + name);
}

const OSMesaApi& osmesa() {
    static const OSMesaApi api = [] {
        // The library this build was configured with (its development link, which names the
        // same file as the soname), then the soname itself.
        void* lib = nullptr;
        for (const char* name : {AA_OSMESA_LIBRARY, "libOSMesa.so.8"})
            if ((lib = dlopen(name, RTLD_NOW | RTLD_GLOBAL))) break;
        if (!lib)
            throw Unavailable(std::string("osmesa: cannot load ") + AA_OSMESA_LIBRARY + ": " +
                              one_line(dlerror(), 200));
        OSMesaApi a;
        resolve(lib, a.create_context_ext, "OSMesaCreateContextExt");
        resolve(lib, a.destroy_context, "OSMesaDestroyContext");
        resolve(lib, a.make_current, "OSMesaMakeCurrent");
        resolve(lib, a.pixel_store, "OSMesaPixelStore");
        resolve(lib, a.get_proc_address, "OSMesaGetProcAddress");
        return a;
    }();
    return api;
}

class OSMesaBackendContext final : public Context {
  public:
    explicit OSMesaBackendContext(const ContextConfig& config)
        : Context(Backend::OSMesa, config.width, config.height),
          pixels_(std::size_t(config.width) * config.height * 4) {
        // RGBA8 colour, 24-bit depth, 8-bit stencil, and the 16-bit (per channel) accumulation
        // buffer when asked: the visual the book's accumulation samples assume. The context is
        // a 4.5 compatibility one on Mesa 22.3 (it needs no profile attribute).
        const GLint accum_bits = config.accum_buffer ? 16 : 0;
        ctx_ = osmesa().create_context_ext(OSMESA_RGBA, 24, 8, accum_bits, nullptr);
        if (!ctx_) throw Unavailable("osmesa: OSMesaCreateContextExt failed");
        try {
            make_current();
            initialise([](const char* name) { return osmesa_proc_address(name); });
            if (config.accum_buffer) set_accum_bits(get_integer(0x0D58 /* GL_ACCUM_RED_BITS */));
            set_device_name("osmesa");
        } catch (...) {
            release_if_current();
            osmesa().destroy_context(ctx_);
            throw;
        }
    }

    ~OSMesaBackendContext() override {
        release_if_current();
        osmesa().destroy_context(ctx_);
    }

  protected:
    void do_make_current() override {
        // Y up (row 0 = bottom) is OSMesa's default and matches aa::Image; say so explicitly.
        if (!osmesa().make_current(ctx_, pixels_.data(), GL_UNSIGNED_BYTE, width(), height()))
            throw Unavailable("osmesa: OSMesaMakeCurrent failed for " + std::to_string(width()) +
                              "x" + std::to_string(height()) + " (larger than OSMESA_MAX_WIDTH?)");
        osmesa().pixel_store(OSMESA_Y_UP, 1);
    }
    void do_release() override { osmesa().make_current(nullptr, nullptr, 0, 0, 0); }

  private:
    OSMesaContext ctx_ = nullptr;
    std::vector<unsigned char> pixels_;
};

} // namespace

void* osmesa_proc_address(const char* name) {
    return reinterpret_cast<void*>(osmesa().get_proc_address(name));
}

std::unique_ptr<Context> create_osmesa_context(const ContextConfig& config) {
    return std::make_unique<OSMesaBackendContext>(config);
}

} // namespace aa::gl::detail
