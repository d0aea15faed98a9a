// Framebuffer objects: render targets of a given size, sample count and colour format, and
// read-back into aa::Image.
#pragma once

#include "image/image.h"

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace aa::gl {

class Context;

enum class ColorFormat { RGBA8, RGBA16F, RGBA32F };
// "rgba8", "rgba16f", "rgba32f" (case-insensitive); BadInput otherwise.
ColorFormat parse_color_format(const std::string& name);
std::string to_string(ColorFormat format);
unsigned to_gl(ColorFormat format); // GL_RGBA8, GL_RGBA16F, GL_RGBA32F

struct FramebufferConfig {
    int width = 64, height = 64;
    int samples = 1; // requested; <= 1 = single-sampled. The driver may round it (llvmpipe: 4)
    ColorFormat color = ColorFormat::RGBA8;
    bool depth = true; // a depth24/stencil8 attachment with the same sample count
    // Make the colour attachment a texture (for reading it in a shader) instead of a
    // renderbuffer: GL_TEXTURE_2D, or with samples > 1 GL_TEXTURE_2D_MULTISAMPLE with fixed
    // sample locations (texelFetch on a sampler2DMS reads sample by sample: a shader resolve).
    bool color_texture = false;
};

class Framebuffer {
  public:
    // Throws aa::Unavailable when the size exceeds GL_MAX_RENDERBUFFER_SIZE, the sample count
    // exceeds GL_MAX_SAMPLES or the driver reports the FBO incomplete (status named).
    Framebuffer(Context& ctx, const FramebufferConfig& config);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    // Binds for drawing and reading and sets the viewport to the whole target.
    void bind();
    // Copies (blits) the colour into `target`, resolving multisampling; sizes must match.
    void resolve_to(Framebuffer& target);
    // The colour attachment as an Image (row 0 = bottom). Multisampled targets are resolved
    // into a single-sampled one of the same format first. RGBA8 values are exactly v / 255.
    Image read_rgba();

    int width() const { return config_.width; }
    int height() const { return config_.height; }
    int requested_samples() const { return config_.samples; }
    // The samples GL actually allocated (GL_RENDERBUFFER_SAMPLES): 0 = single-sampled.
    int samples() const { return samples_; }
    bool multisampled() const { return samples_ > 0; }
    ColorFormat color_format() const { return config_.color; }
    unsigned id() const { return fbo_; }
    // 0 unless config.color_texture; GL_TEXTURE_2D_MULTISAMPLE when multisampled()
    unsigned color_texture() const { return color_tex_; }
    Context& context() const { return ctx_; }

  private:
    void release() noexcept;

    Context& ctx_;
    FramebufferConfig config_;
    int samples_ = 0;
    unsigned fbo_ = 0, color_rb_ = 0, color_tex_ = 0, depth_rb_ = 0;
};

// Reads the colour of the framebuffer bound for reading (rectangle x, y, w, h) as floats.
// RGBA8 targets are read as bytes and mapped v / 255 exactly; float targets are read as floats.
Image read_rgba(Context& ctx, int x, int y, int width, int height, ColorFormat format);

// The sample positions of the framebuffer bound for drawing (glGetMultisamplefv), each in
// [0, 1) of the pixel, y up. Empty for a single-sampled target.
std::vector<glm::vec2> sample_positions(Context& ctx);
std::vector<glm::vec2> sample_positions(Framebuffer& fb);

// "GL_FRAMEBUFFER_COMPLETE", "GL_FRAMEBUFFER_UNSUPPORTED", ... (glCheckFramebufferStatus).
std::string framebuffer_status_name(unsigned status);

int max_samples(Context& ctx);           // GL_MAX_SAMPLES
int max_renderbuffer_size(Context& ctx); // GL_MAX_RENDERBUFFER_SIZE
int max_texture_size(Context& ctx);      // GL_MAX_TEXTURE_SIZE

} // namespace aa::gl
