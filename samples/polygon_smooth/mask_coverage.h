// polygon_smooth's --coverage msaa path: the book's remark that implementations "translate the
// coverage mask into an alpha coverage value", done in the open.
//
// Blending happens per sample in a multisampled target, so the mask's share cannot reach a
// single-sampled blend from one draw (writing one sample per pixel through gl_SampleMask
// fails: the mask is ANDed with the fragment's own coverage, tried). Instead, per polygon,
// scissored to its bounding box: (1) the polygon alone in white into an N-sample target cleared
// to 0, (2) a blit resolves it to k/N per pixel, (3) a pass over the box blends colour with
// alpha = colour alpha x k/N into the RGBA8 target. Correct by construction, and slow: three
// passes per polygon. Discs are drawn in step (1) as 64-gons (their edge within 1.2e-3 r px of
// the circle, far below one sample's 1/N).
#pragma once

#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/functions.h"
#include "gl/shader.h"
#include "polygon_smooth/technique.h"

#include <cmath>
#include <glm/glm.hpp>
#include <vector>

namespace aa::polygon_smooth {

class MaskCoverage {
  public:
    MaskCoverage(gl::Context& ctx, int width, int height, const std::vector<WindowShape>& shapes,
                 int samples)
        : ctx_(ctx), width_(width), height_(height),
          cover_(ctx, {.width = width_, .height = height_, .samples = samples, .depth = false}),
          resolved_(ctx,
                    {.width = width_, .height = height_, .depth = false, .color_texture = true}),
          fill_(ctx, {kFillVertex, "", kFillFragment}, kFillAttributes, 1),
          blend_(ctx, {gl::FullscreenPass::vertex_shader(), "", kCoverageBlendFragment}), vao_(ctx),
          pass_(ctx) {
        std::vector<float> xy;
        for (const WindowShape& p : shapes) {
            std::vector<glm::dvec2> poly = p.polygon;
            if (p.disc) {
                poly.clear();
                for (int k = 0; k < 64; ++k) {
                    const double a = 2 * 3.14159265358979323846 * k / 64;
                    poly.push_back(p.centre + p.radius * glm::dvec2(std::cos(a), std::sin(a)));
                }
            }
            Item item{int(xy.size() / 2), 0, p.color, {width_, height_}, {0, 0}};
            for (std::size_t k = 1; k + 1 < poly.size(); ++k) // a fan of the convex polygon
                for (const glm::dvec2& v : {poly[0], poly[k], poly[k + 1]}) {
                    xy.push_back(float(v.x)), xy.push_back(float(v.y));
                    item.count += 1;
                }
            for (const glm::dvec2& v : poly) {
                item.lo = glm::min(item.lo, glm::ivec2(glm::floor(v)) - 1);
                item.hi = glm::max(item.hi, glm::ivec2(glm::ceil(v)) + 1);
            }
            item.lo = glm::max(item.lo, glm::ivec2(0));
            item.hi = glm::min(item.hi, glm::ivec2(width_, height_));
            if (item.count > 0 && item.hi.x > item.lo.x && item.hi.y > item.lo.y)
                items_.push_back(item);
        }
        const gl::Functions& gl = ctx.gl();
        gl.GenBuffers(1, &vbo_);
        vao_.bind();
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(xy.size() * sizeof(float)), xy.data(),
                      GL_STATIC_DRAW);
        gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
        gl.EnableVertexAttribArray(0);
        gl.BindVertexArray(0);
        fill_.use();
        gl.Uniform2f(fill_.uniform("u_size"), float(width_), float(height_));
        blend_.set("u_coverage", 0);
        gl.UseProgram(0);
        ctx.check();
    }
    ~MaskCoverage() {
        if (vbo_) ctx_.gl().DeleteBuffers(1, &vbo_);
    }
    MaskCoverage(const MaskCoverage&) = delete;
    MaskCoverage& operator=(const MaskCoverage&) = delete;

    int samples() const { return cover_.samples(); }

    // Blends every polygon, in order, into `target` (the blend function is the caller's).
    void draw(gl::Framebuffer& target) {
        const gl::Functions& gl = ctx_.gl();
        gl.Enable(GL_SCISSOR_TEST);
        for (const Item& it : items_) {
            gl.Scissor(it.lo.x, it.lo.y, it.hi.x - it.lo.x, it.hi.y - it.lo.y);
            cover_.bind(); // (1) the polygon's samples
            gl.Disable(GL_BLEND);
            gl.Enable(GL_MULTISAMPLE);
            gl.ClearColor(0, 0, 0, 0);
            gl.Clear(GL_COLOR_BUFFER_BIT);
            fill_.use();
            vao_.bind();
            gl.DrawArrays(GL_TRIANGLES, it.first, it.count);
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, cover_.id()); // (2) k/N per pixel
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved_.id());
            gl.BlitFramebuffer(it.lo.x, it.lo.y, it.hi.x, it.hi.y, it.lo.x, it.lo.y, it.hi.x,
                               it.hi.y, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            target.bind(); // (3) colour with alpha = colour alpha x k/N, blended
            gl.Enable(GL_BLEND);
            blend_.use();
            gl.Uniform4f(blend_.uniform("u_color"), float(it.color.r), float(it.color.g),
                         float(it.color.b), float(it.color.a));
            gl.ActiveTexture(GL_TEXTURE0);
            gl.BindTexture(GL_TEXTURE_2D, resolved_.color_texture());
            pass_.draw();
        }
        gl.Disable(GL_SCISSOR_TEST);
        gl.BindTexture(GL_TEXTURE_2D, 0);
        gl.UseProgram(0);
        ctx_.check();
    }

  private:
    struct Item {
        int first, count;
        glm::dvec4 color;
        glm::ivec2 lo, hi; // scissor box, pixels
    };
    static constexpr const char* kFillAttributes[] = {"a_xy"};
    static constexpr const char* kFillVertex = R"(#version 330
uniform vec2 u_size;
in vec2 a_xy; // window position, pixels
void main() { gl_Position = vec4(a_xy / u_size * 2.0 - 1.0, 0.0, 1.0); }
)";
    static constexpr const char* kFillFragment = R"(#version 330
out vec4 frag_color;
void main() { frag_color = vec4(1.0); }
)";
    static constexpr const char* kCoverageBlendFragment = R"(#version 330
uniform sampler2D u_coverage;
uniform vec4 u_color;
out vec4 frag_color;
void main() {
    float k = texelFetch(u_coverage, ivec2(gl_FragCoord.xy), 0).r;
    frag_color = vec4(u_color.rgb, u_color.a * k);
}
)";

    gl::Context& ctx_;
    int width_, height_;
    gl::Framebuffer cover_, resolved_;
    gl::Program fill_, blend_;
    gl::VertexArray vao_;
    gl::FullscreenPass pass_;
    unsigned vbo_ = 0;
    std::vector<Item> items_;
};

} // namespace aa::polygon_smooth
