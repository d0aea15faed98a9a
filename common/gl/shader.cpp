#include "gl/shader.h"

#include "core/errors.h"
#include "gl/context.h"
#include "gl/functions.h"

#include <vector>

namespace aa::gl {

namespace {

GLuint compile(const Functions& gl, GLenum stage, const std::string& source, const char* name) {
    GLuint s = gl.CreateShader(stage);
    const char* text = source.c_str();
    gl.ShaderSource(s, 1, &text, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        gl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(std::size_t(len > 1 ? len : 1));
        gl.GetShaderInfoLog(s, GLsizei(log.size()), nullptr, log.data());
        gl.DeleteShader(s);
        // Not BadInput: the sources are ours; a driver that rejects them lacks something.
        throw Unavailable(std::string(name) + " shader does not compile: " + log.data());
    }
    return s;
}

} // namespace

Program::Program(Context& ctx, const ShaderSources& src, const char* const* attributes,
                 int attribute_count)
    : ctx_(ctx) {
    ctx.make_current();
    const Functions& gl = ctx.gl();
    std::vector<GLuint> shaders;
    try {
        shaders.push_back(compile(gl, GL_VERTEX_SHADER, src.vertex, "vertex"));
        if (!src.geometry.empty())
            shaders.push_back(compile(gl, GL_GEOMETRY_SHADER, src.geometry, "geometry"));
        shaders.push_back(compile(gl, GL_FRAGMENT_SHADER, src.fragment, "fragment"));
    } catch (...) {
        for (GLuint s : shaders)
            gl.DeleteShader(s);
        throw;
    }
    program_ = gl.CreateProgram();
    for (GLuint s : shaders)
        gl.AttachShader(program_, s);
    for (int i = 0; i < attribute_count; ++i)
        gl.BindAttribLocation(program_, GLuint(i), attributes[i]);
    gl.BindFragDataLocation(program_, 0, "frag_color");
    gl.LinkProgram(program_);
    for (GLuint s : shaders)
        gl.DeleteShader(s); // flagged; freed with the program
    GLint ok = 0;
    gl.GetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        gl.GetProgramiv(program_, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(std::size_t(len > 1 ? len : 1));
        gl.GetProgramInfoLog(program_, GLsizei(log.size()), nullptr, log.data());
        gl.DeleteProgram(program_);
        program_ = 0;
        throw Unavailable(std::string("program does not link: ") + log.data());
    }
    ctx.check();
}

Program::~Program() {
    if (!program_) return;
    try {
        ctx_.make_current();
        // A program deleted while current stays alive until it is unbound; code that saved
        // GL_CURRENT_PROGRAM meanwhile (SceneRenderer::draw) would then restore a name that
        // no longer exists (GL_INVALID_VALUE, seen in perf_targets). Unbind it first.
        GLint current = 0;
        ctx_.gl().GetIntegerv(GL_CURRENT_PROGRAM, &current);
        if (GLuint(current) == program_) ctx_.gl().UseProgram(0);
        ctx_.gl().DeleteProgram(program_);
    } catch (...) {
    }
}

void Program::use() {
    ctx_.make_current();
    ctx_.gl().UseProgram(program_);
}

int Program::uniform(const char* name) const {
    return ctx_.gl().GetUniformLocation(program_, name);
}

void Program::set(const char* name, int value) {
    use();
    ctx_.gl().Uniform1i(uniform(name), value);
}

void Program::set(const char* name, float value) {
    use();
    ctx_.gl().Uniform1f(uniform(name), value);
}

} // namespace aa::gl
