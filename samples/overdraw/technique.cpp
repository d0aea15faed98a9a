#include "overdraw/technique.h"

#include "gl/functions.h"
#include "scene/jitter.h"

#include <string>

namespace aa::overdraw {
namespace {

// The reconstruction filter as a texture pass: output pixel (i, j) sums the supersamples whose
// centres lie within the filter's support, weighted by the filter (its profile generated from
// patterns/filter.h), and divides by the weights.
std::string filter_fragment(const Filter& filter) {
    return "#version 330\n" + filter.glsl("profile") + R"(
uniform sampler2D supersamples; // (W + 2A) K x (H + 2A) K texels, fetched without filtering
uniform int factor;             // K supersamples per pixel per axis
uniform int apron;              // A extra pixels rendered on every side
uniform float radius;           // filter support, in output pixels
out vec4 colour;

void main() {
    vec2 centre = floor(gl_FragCoord.xy) + 0.5 + float(apron); // in big-image output pixels
    float K = float(factor);
    // Supersample a has its centre at (a + 0.5) / K output pixels.
    ivec2 lo = ivec2(ceil((centre - radius) * K - 0.5));
    ivec2 hi = ivec2(floor((centre + radius) * K - 0.5));
    vec4 sum = vec4(0.0);
    float weights = 0.0;
    for (int b = lo.y; b <= hi.y; ++b) {
        float wy = profile((float(b) + 0.5) / K - centre.y);
        for (int a = lo.x; a <= hi.x; ++a) {
            float w = wy * profile((float(a) + 0.5) / K - centre.x);
            sum += w * texelFetch(supersamples, ivec2(a, b), 0);
            weights += w;
        }
    }
    colour = sum / weights;
})";
}

// The scene as the K-times-larger window must draw it: line widths and point sizes are in
// pixels, so they grow by K too.
Scene scaled_for_overdraw(Scene scene, int factor) {
    for (Primitive& p : scene.primitives) {
        p.width *= factor;
        p.size *= factor;
    }
    return scene;
}

} // namespace

glm::ivec2 big_window_size(const Scene& scene, const Settings& s) {
    const int apron = s.filter.apron_px();
    return {(scene.width + 2 * apron) * s.factor, (scene.height + 2 * apron) * s.factor};
}

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : ctx_(ctx), factor_(s.factor), apron_(s.filter.apron_px()),
      big_scene_(scaled_for_overdraw(scene, s.factor)),
      widened_(widened_projection(scene.projection, apron_, scene.width, scene.height)),
      renderer_(ctx, big_scene_), big_(ctx, big_target(scene)),
      result_(ctx, {.width = scene.width,
                    .height = scene.height,
                    .color = gl::ColorFormat::RGBA32F,
                    .depth = false}),
      downsample_(ctx, {gl::FullscreenPass::vertex_shader(), "", filter_fragment(s.filter)}),
      pass_(ctx) {
    downsample_.set("supersamples", 0);
    downsample_.set("factor", factor_);
    downsample_.set("apron", apron_);
    downsample_.set("radius", float(s.filter.radius));
}

// (W + 2A) K x (H + 2A) K with depth, its colour a texture the filter pass reads (the program
// checks its size against the driver's limits before it builds the technique).
gl::FramebufferConfig Technique::big_target(const Scene& scene) const {
    return {.width = (scene.width + 2 * apron_) * factor_,
            .height = (scene.height + 2 * apron_) * factor_,
            .color = gl::ColorFormat::RGBA8,
            .depth = true,
            .color_texture = true};
}

// [technique]
Image Technique::frame() {
    const gl::Functions& gl = ctx_.gl();
    // 1. Overdraw: the scene in a window K times larger (and A pixels wider on every side), its
    //    line widths and point sizes K times larger too: one point sample per big pixel.
    big_.bind();
    renderer_.clear();
    renderer_.draw(widened_.matrix());
    // 2. Postfilter with texture mapping: each output pixel the filter-weighted average of the
    //    supersamples under the filter's support, the big image read as a texture.
    result_.bind();
    downsample_.use();
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, big_.color_texture());
    pass_.draw();
    return result_.read_rgba();
}
// [/technique]

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

} // namespace aa::overdraw
