// The GL entry points the suite calls, loaded per context (never linked directly).
//
// Why a table: libOSMesa.so exports ~1300 gl* symbols and GLVND's libOpenGL.so ~1000. When a
// program links both, every direct glFoo() call binds to whichever library the linker saw first,
// and with libOpenGL first the calls made while an OSMesa context is current go to GLVND's
// dispatch, which has no context, and silently do nothing (glGetString returns NULL: measured
// here with Mesa 22.3.6). Each Context therefore loads this table from its own
// OSMesaGetProcAddress / eglGetProcAddress, and all library code calls through `ctx.gl()`.
//
// Include this header only where raw GL calls are made; the rest of the API needs no GL header.
#pragma once

#include <GL/glcorearb.h>
#include <string>

// Compatibility-profile names that the core header leaves out (values from the GL 4.5
// compatibility specification). The accumulation buffer and point smoothing are compat-only.
#ifndef GL_ACCUM
#define GL_ACCUM 0x0100
#define GL_LOAD 0x0101
#define GL_RETURN 0x0102
#define GL_MULT 0x0103
#define GL_ADD 0x0104
#endif
#ifndef GL_ACCUM_BUFFER_BIT
#define GL_ACCUM_BUFFER_BIT 0x00000200
#endif
#ifndef GL_ACCUM_RED_BITS
#define GL_ACCUM_RED_BITS 0x0D58
#define GL_ACCUM_GREEN_BITS 0x0D59
#define GL_ACCUM_BLUE_BITS 0x0D5A
#define GL_ACCUM_ALPHA_BITS 0x0D5B
#endif
#ifndef GL_POINT_SMOOTH
#define GL_POINT_SMOOTH 0x0B10
#define GL_POINT_SMOOTH_HINT 0x0C51
#endif
#ifndef GL_POINT_SPRITE
#define GL_POINT_SPRITE 0x8861
#endif
// Fixed-function texturing and client arrays (texture_brush's legacy path).
#ifndef GL_TEXTURE_ENV
#define GL_TEXTURE_ENV 0x2300
#define GL_TEXTURE_ENV_MODE 0x2200
#define GL_MODULATE 0x2100
#define GL_ALPHA8 0x803C
#define GL_VERTEX_ARRAY 0x8074
#define GL_COLOR_ARRAY 0x8076
#define GL_TEXTURE_COORD_ARRAY 0x8078
#define GL_MODELVIEW 0x1700
#define GL_PROJECTION 0x1701
#endif

namespace aa::gl {

using PFNGLACCUMPROC_AA = void(APIENTRYP)(GLenum op, GLfloat value);
using PFNGLCLEARACCUMPROC_AA = void(APIENTRYP)(GLfloat r, GLfloat g, GLfloat b, GLfloat a);
using PFNGLTEXENVIPROC_AA = void(APIENTRYP)(GLenum target, GLenum pname, GLint param);
using PFNGLCLIENTSTATEPROC_AA = void(APIENTRYP)(GLenum array);
using PFNGLARRAYPOINTERPROC_AA = void(APIENTRYP)(GLint size, GLenum type, GLsizei stride,
                                                 const void* pointer);
using PFNGLMATRIXMODEPROC_AA = void(APIENTRYP)(GLenum mode);
using PFNGLLOADMATRIXFPROC_AA = void(APIENTRYP)(const GLfloat* m);
using PFNGLLOADIDENTITYPROC_AA = void(APIENTRYP)();

// X(pointer type, name without the "gl" prefix). Every entry must exist in GL 3.3 core or in
// the compatibility profile of every context we create (both backends give 4.5 compat here).
#define AA_GL_FUNCTIONS(X)                                                                         \
    X(PFNGLGETSTRINGPROC, GetString)                                                               \
    X(PFNGLGETSTRINGIPROC, GetStringi)                                                             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                           \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                                               \
    X(PFNGLGETBOOLEANVPROC, GetBooleanv)                                                           \
    X(PFNGLGETERRORPROC, GetError)                                                                 \
    X(PFNGLENABLEPROC, Enable)                                                                     \
    X(PFNGLDISABLEPROC, Disable)                                                                   \
    X(PFNGLISENABLEDPROC, IsEnabled)                                                               \
    X(PFNGLHINTPROC, Hint)                                                                         \
    X(PFNGLFINISHPROC, Finish)                                                                     \
    X(PFNGLFLUSHPROC, Flush)                                                                       \
    X(PFNGLVIEWPORTPROC, Viewport)                                                                 \
    X(PFNGLSCISSORPROC, Scissor)                                                                   \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                                             \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                             \
    X(PFNGLCLEARSTENCILPROC, ClearStencil)                                                         \
    X(PFNGLCLEARPROC, Clear)                                                                       \
    X(PFNGLCOLORMASKPROC, ColorMask)                                                               \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                               \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                               \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                                               \
    X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                                               \
    X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                                       \
    X(PFNGLLINEWIDTHPROC, LineWidth)                                                               \
    X(PFNGLPOINTSIZEPROC, PointSize)                                                               \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                           \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                                             \
    X(PFNGLREADBUFFERPROC, ReadBuffer)                                                             \
    X(PFNGLDRAWBUFFERPROC, DrawBuffer)                                                             \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                                   \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                             \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                                   \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                   \
    X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                                         \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                                     \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                                 \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                           \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                                 \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                     \
    X(PFNGLGETRENDERBUFFERPARAMETERIVPROC, GetRenderbufferParameteriv)                             \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                                   \
    X(PFNGLGETMULTISAMPLEFVPROC, GetMultisamplefv)                                                 \
    X(PFNGLSAMPLEMASKIPROC, SampleMaski)                                                           \
    X(PFNGLSAMPLECOVERAGEPROC, SampleCoverage)                                                     \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                                           \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                     \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                                           \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                                       \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                             \
    X(PFNGLTEXIMAGE2DMULTISAMPLEPROC, TexImage2DMultisample)                                       \
    X(PFNGLGETTEXLEVELPARAMETERIVPROC, GetTexLevelParameteriv)                                     \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                                       \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                                       \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                             \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                       \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                             \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                             \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                                       \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                                   \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                             \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                                   \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                           \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                   \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                             \
    X(PFNGLCREATESHADERPROC, CreateShader)                                                         \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                                         \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                         \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                                       \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                           \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                 \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                       \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                       \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                                         \
    X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                             \
    X(PFNGLBINDFRAGDATALOCATIONPROC, BindFragDataLocation)                                         \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                           \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                         \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                               \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                             \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                             \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                                               \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                                               \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                                               \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                                               \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)

// Entry points that a context may lack; check the version or extension before calling.
#define AA_GL_OPTIONAL_FUNCTIONS(X)                                                                \
    X(PFNGLDEBUGMESSAGECALLBACKPROC, DebugMessageCallback) /* GL 4.3 / KHR_debug */                \
    X(PFNGLDEBUGMESSAGECONTROLPROC, DebugMessageControl)                                           \
    X(PFNGLMINSAMPLESHADINGPROC, MinSampleShading) /* GL 4.0 */                                    \
    X(PFNGLACCUMPROC_AA, Accum)                    /* compatibility profile only */                \
    X(PFNGLCLEARACCUMPROC_AA, ClearAccum)                                                          \
    X(PFNGLTEXENVIPROC_AA, TexEnvi)                                                                \
    X(PFNGLCLIENTSTATEPROC_AA, EnableClientState)                                                  \
    X(PFNGLCLIENTSTATEPROC_AA, DisableClientState)                                                 \
    X(PFNGLARRAYPOINTERPROC_AA, VertexPointer)                                                     \
    X(PFNGLARRAYPOINTERPROC_AA, TexCoordPointer)                                                   \
    X(PFNGLARRAYPOINTERPROC_AA, ColorPointer)                                                      \
    X(PFNGLMATRIXMODEPROC_AA, MatrixMode)                                                          \
    X(PFNGLLOADMATRIXFPROC_AA, LoadMatrixf)                                                        \
    X(PFNGLLOADIDENTITYPROC_AA, LoadIdentity)

struct Functions {
#define AA_GL_DECLARE(type, name) type name = nullptr;
    AA_GL_FUNCTIONS(AA_GL_DECLARE)
    AA_GL_OPTIONAL_FUNCTIONS(AA_GL_DECLARE)
#undef AA_GL_DECLARE
};

// GL enum -> its name ("GL_INVALID_OPERATION"), or the number in hex when unknown.
std::string error_name(GLenum error);

} // namespace aa::gl
