// GL entry points outside the Functions table (gl/functions.h), looked up from the backend
// that owns the context, for code that needs one or two optional calls (the accumulator's
// glBindImageTexture). The same rule as the table: never call the exported gl* symbols, since
// libOSMesa and GLVND's libOpenGL both export them and only the backend's own lookup reaches
// the context that is current.
#include "gl/backends.h"

#include <EGL/egl.h>

namespace aa::gl::detail {

void* proc_address(Backend backend, const char* name) {
#if AA_HAVE_OSMESA
#if AA_HAVE_OSMESA
    if (backend == Backend::OSMesa) return osmesa_proc_address(name);
#endif
#endif
    if (backend == Backend::EGL) return reinterpret_cast<void*>(eglGetProcAddress(name));
    return nullptr;
}

} // namespace aa::gl::detail
