#include "gl/framebuffer.h"

#include "core/errors.h"
#include "gl/context.h"
#include "gl/functions.h"

#include <cctype>
#include <cstdint>
#include <cstdio>

namespace aa::gl {

std::string framebuffer_status_name(unsigned s) {
    switch (s) {
    case GL_FRAMEBUFFER_COMPLETE:
        return "GL_FRAMEBUFFER_COMPLETE";
    case GL_FRAMEBUFFER_UNDEFINED:
        return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
        return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
        return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER:
        return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
    case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER:
        return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
    case GL_FRAMEBUFFER_UNSUPPORTED:
        return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
        return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS:
        return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
    default: {
        char buf[32];
        std::snprintf(buf, sizeof buf, "status 0x%04X", unsigned(s));
        return buf;
    }
    }
}

namespace {

std::string size_text(int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

} // namespace

ColorFormat parse_color_format(const std::string& name) {
    std::string n;
    for (char c : name)
        n += char(std::tolower(static_cast<unsigned char>(c)));
    if (n == "rgba8") return ColorFormat::RGBA8;
    if (n == "rgba16f") return ColorFormat::RGBA16F;
    if (n == "rgba32f") return ColorFormat::RGBA32F;
    throw BadInput("colour format: unknown '" + name + "' (expected rgba8, rgba16f or rgba32f)");
}

std::string to_string(ColorFormat f) {
    switch (f) {
    case ColorFormat::RGBA8:
        return "rgba8";
    case ColorFormat::RGBA16F:
        return "rgba16f";
    case ColorFormat::RGBA32F:
        return "rgba32f";
    }
    return "?";
}

unsigned to_gl(ColorFormat f) {
    switch (f) {
    case ColorFormat::RGBA8:
        return GL_RGBA8;
    case ColorFormat::RGBA16F:
        return GL_RGBA16F;
    case ColorFormat::RGBA32F:
        return GL_RGBA32F;
    }
    return GL_RGBA8;
}

int max_samples(Context& ctx) {
    ctx.make_current();
    GLint v = 0;
    ctx.gl().GetIntegerv(GL_MAX_SAMPLES, &v);
    ctx.check();
    return v;
}

int max_renderbuffer_size(Context& ctx) {
    ctx.make_current();
    GLint v = 0;
    ctx.gl().GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &v);
    ctx.check();
    return v;
}

int max_texture_size(Context& ctx) {
    ctx.make_current();
    GLint v = 0;
    ctx.gl().GetIntegerv(GL_MAX_TEXTURE_SIZE, &v);
    ctx.check();
    return v;
}

Framebuffer::Framebuffer(Context& ctx, const FramebufferConfig& config)
    : ctx_(ctx), config_(config) {
    const int max_size = max_renderbuffer_size(ctx);
    if (config.width < 1 || config.height < 1 || config.width > max_size ||
        config.height > max_size)
        throw Unavailable("framebuffer " + size_text(config.width, config.height) +
                          ": each side must be 1.." + std::to_string(max_size) +
                          " (GL_MAX_RENDERBUFFER_SIZE)");
    const int requested = config.samples <= 1 ? 0 : config.samples;
    const int max_n = max_samples(ctx);
    if (requested > max_n)
        throw Unavailable("framebuffer: " + std::to_string(requested) +
                          " samples requested, GL_MAX_SAMPLES is " + std::to_string(max_n));

    const Functions& gl = ctx.gl();
    gl.GenFramebuffers(1, &fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    if (config.color_texture && requested > 0) {
        gl.GenTextures(1, &color_tex_);
        gl.BindTexture(GL_TEXTURE_2D_MULTISAMPLE, color_tex_);
        // Fixed sample locations: required when a texture and a renderbuffer (the depth
        // attachment) share a framebuffer, and what a shader resolve needs in every pixel.
        gl.TexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, requested, to_gl(config.color),
                                 config.width, config.height, GL_TRUE);
        gl.GetTexLevelParameteriv(GL_TEXTURE_2D_MULTISAMPLE, 0, GL_TEXTURE_SAMPLES, &samples_);
        gl.BindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
        gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE,
                                color_tex_, 0);
    } else if (config.color_texture) {
        const bool is8 = config.color == ColorFormat::RGBA8;
        gl.GenTextures(1, &color_tex_);
        gl.BindTexture(GL_TEXTURE_2D, color_tex_);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GLint(to_gl(config.color)), config.width, config.height, 0,
                      GL_RGBA, is8 ? GL_UNSIGNED_BYTE : GL_FLOAT, nullptr);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        gl.BindTexture(GL_TEXTURE_2D, 0);
        gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_tex_, 0);
    } else {
        gl.GenRenderbuffers(1, &color_rb_);
        gl.BindRenderbuffer(GL_RENDERBUFFER, color_rb_);
        gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, requested, to_gl(config.color),
                                          config.width, config.height);
        // What the driver really allocated: llvmpipe rounds 2 up to 4, for example.
        gl.GetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &samples_);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   color_rb_);
    }
    if (config.depth) {
        gl.GenRenderbuffers(1, &depth_rb_);
        gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
        // The same REQUESTED count gives the same actual count as the colour attachment.
        gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, requested, GL_DEPTH24_STENCIL8,
                                          config.width, config.height);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                   depth_rb_);
    }
    gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    try {
        ctx.check();
        if (status != GL_FRAMEBUFFER_COMPLETE)
            throw Unavailable("framebuffer " + size_text(config.width, config.height) + " " +
                              to_string(config.color) + " with " + std::to_string(requested) +
                              " samples: " + framebuffer_status_name(status));
    } catch (...) {
        release(); // the constructor did not finish, so no destructor will run: free it here
        throw;
    }
    gl.Viewport(0, 0, config.width, config.height);
    ctx.check();
}

Framebuffer::~Framebuffer() {
    release();
}

void Framebuffer::release() noexcept {
    if (!fbo_ && !color_rb_ && !color_tex_ && !depth_rb_) return;
    try {
        ctx_.make_current();
    } catch (...) {
        return; // the context cannot be made current: its objects die with it
    }
    const Functions& gl = ctx_.gl();
    GLint bound = 0;
    gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &bound);
    if (GLuint(bound) == fbo_) gl.BindFramebuffer(GL_FRAMEBUFFER, ctx_.default_framebuffer());
    if (fbo_) gl.DeleteFramebuffers(1, &fbo_);
    if (color_rb_) gl.DeleteRenderbuffers(1, &color_rb_);
    if (depth_rb_) gl.DeleteRenderbuffers(1, &depth_rb_);
    if (color_tex_) gl.DeleteTextures(1, &color_tex_);
    fbo_ = color_rb_ = depth_rb_ = color_tex_ = 0;
}

void Framebuffer::bind() {
    ctx_.make_current();
    ctx_.gl().BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    ctx_.gl().Viewport(0, 0, config_.width, config_.height);
    ctx_.check();
}

void Framebuffer::resolve_to(Framebuffer& target) {
    if (target.width() != width() || target.height() != height())
        throw Unavailable("framebuffer resolve: sizes differ (" + size_text(width(), height()) +
                          " to " + size_text(target.width(), target.height()) + ")");
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, target.fbo_);
    // A multisample resolve averages the samples of each pixel (the box filter over the pixel,
    // as the book's 10.2 describes for multisampling); NEAREST is required when sizes match.
    gl.BlitFramebuffer(0, 0, width(), height(), 0, 0, width(), height(), GL_COLOR_BUFFER_BIT,
                       GL_NEAREST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo_);
    ctx_.check();
}

Image Framebuffer::read_rgba() {
    if (multisampled()) {
        Framebuffer resolved(ctx_, {config_.width, config_.height, 1, config_.color, false});
        resolve_to(resolved);
        Image img = resolved.read_rgba();
        bind();
        return img;
    }
    ctx_.make_current();
    ctx_.gl().BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    return gl::read_rgba(ctx_, 0, 0, config_.width, config_.height, config_.color);
}

Image read_rgba(Context& ctx, int x, int y, int width, int height, ColorFormat format) {
    ctx.make_current();
    const Functions& gl = ctx.gl();
    Image img(width, height);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
    // glReadPixels returns the bottom row first, which is aa::Image's order: no flip.
    if (format == ColorFormat::RGBA8) {
        std::vector<std::uint8_t> bytes(img.rgba.size());
        gl.ReadPixels(x, y, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
        ctx.check();
        for (std::size_t i = 0; i < bytes.size(); ++i)
            img.rgba[i] = float(bytes[i]) / 255.0f;
    } else {
        gl.ReadPixels(x, y, width, height, GL_RGBA, GL_FLOAT, img.rgba.data());
        ctx.check();
    }
    return img;
}

std::vector<glm::vec2> sample_positions(Context& ctx) {
    ctx.make_current();
    const Functions& gl = ctx.gl();
    GLint samples = 0;
    gl.GetIntegerv(GL_SAMPLES, &samples);
    std::vector<glm::vec2> out;
    for (GLint i = 0; i < samples; ++i) {
        GLfloat p[2] = {0, 0};
        gl.GetMultisamplefv(GL_SAMPLE_POSITION, GLuint(i), p);
        out.emplace_back(p[0], p[1]);
    }
    ctx.check();
    return out;
}

std::vector<glm::vec2> sample_positions(Framebuffer& fb) {
    fb.bind();
    return sample_positions(fb.context());
}

} // namespace aa::gl
