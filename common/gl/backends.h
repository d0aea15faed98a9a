// Internal: the two backends' factories (context_osmesa.cpp, context_egl.cpp), and entry points
// looked up from a backend (proc_address.cpp).
#pragma once

#include "gl/context.h"

namespace aa::gl::detail {

#if AA_HAVE_OSMESA
std::unique_ptr<Context> create_osmesa_context(const ContextConfig& config);
// OSMesaGetProcAddress, from the library opened on demand (context_osmesa.cpp).
void* osmesa_proc_address(const char* name);
#endif
std::unique_ptr<Context> create_egl_context(const ContextConfig& config);

// A GL entry point outside the Functions table (gl/functions.h), looked up from the backend that
// owns the context: for code that needs one or two optional calls (glBindImageTexture). nullptr
// when the backend does not know `name`; eglGetProcAddress may return a non-null stub for any
// name, so callers check the GL version or extension first.
void* proc_address(Backend backend, const char* name);

} // namespace aa::gl::detail
