// overdraw — supersampling by overdrawing (book section 10.2.1).
//
// The scene is rendered once into a window K times larger in each direction, then filtered
// down to the final size in GL: a texture-based pass in which each output pixel averages the
// K x K supersamples it covers (box) or a wider, weighted neighbourhood (tent, Gaussian).
// The supersamples sit on a regular grid, so the remaining aliasing is regular too.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "gl/shader.h"
#include "patterns/filter.h"
#include "reference/reference.h"
#include "scene/builtin.h"
#include "scene/jitter.h"

#include <cmath>

using namespace aa;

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

// A: the extra output pixels rendered on every side, so the filter's reach stays inside.
int apron_pixels(const Filter& filter) {
    return filter.kind == FilterKind::Box ? 0 : int(std::ceil(filter.radius));
}

// The same supersamples as point samples of the reference's emulation: positions relative to
// the pixel, filter weights normalised per pixel (they are the same for every pixel).
std::vector<ref::Sample> supersample_grid(int factor, const Filter& filter) {
    std::vector<ref::Sample> samples;
    const int reach = int(std::ceil(filter.radius)) * factor;
    double total = 0.0;
    for (int b = -reach; b < factor + reach; ++b)
        for (int a = -reach; a < factor + reach; ++a) {
            glm::dvec2 p{(a + 0.5) / factor, (b + 0.5) / factor};
            double w = filter.eval(p.x - 0.5, p.y - 0.5);
            if (w <= 0.0) continue;
            samples.push_back({p, w, 0.0});
            total += w;
        }
    for (auto& s : samples)
        s.weight /= total;
    return samples;
}

// The technique's GL objects: the big target with its renderer, the float result and the
// filter pass.
class Overdraw {
  public:
    Overdraw(gl::Context& ctx, const Scene& scene, const Filter& filter, int factor)
        : ctx_(ctx), factor_(factor), apron_(apron_pixels(filter)),
          big_scene_(scaled_for_overdraw(scene, factor)),
          widened_(widened_projection(scene.projection, apron_, scene.width, scene.height)),
          renderer_(ctx, big_scene_), big_(ctx, big_target(scene)),
          result_(ctx, {.width = scene.width,
                        .height = scene.height,
                        .color = gl::ColorFormat::RGBA32F,
                        .depth = false}),
          downsample_(ctx, {gl::FullscreenPass::vertex_shader(), "", filter_fragment(filter)}),
          pass_(ctx) {
        downsample_.set("supersamples", 0);
        downsample_.set("factor", factor_);
        downsample_.set("apron", apron_);
        downsample_.set("radius", float(filter.radius));
    }

    // --- The technique: draw big, then filter down with a texture pass. ---
    Image render_frame() {
        big_.bind();
        renderer_.clear();
        renderer_.draw(widened_.matrix());
        result_.bind();
        downsample_.use();
        ctx_.gl().ActiveTexture(GL_TEXTURE0);
        ctx_.gl().BindTexture(GL_TEXTURE_2D, big_.color_texture());
        pass_.draw();
        return result_.read_rgba();
    }
    // ------------------------------------------------------------------------

  private:
    // (W + 2A) K x (H + 2A) K with depth, its colour a texture the filter pass reads (its size
    // already checked against the driver's limits by SampleApp::context).
    gl::FramebufferConfig big_target(const Scene& scene) const {
        return {.width = (scene.width + 2 * apron_) * factor_,
                .height = (scene.height + 2 * apron_) * factor_,
                .color = gl::ColorFormat::RGBA8,
                .depth = true,
                .color_texture = true};
    }

    gl::Context& ctx_;
    int factor_, apron_;
    Scene big_scene_;
    Projection widened_;
    gl::SceneRenderer renderer_;
    gl::Framebuffer big_, result_;
    gl::Program downsample_;
    gl::FullscreenPass pass_;
};

} // namespace

int main(int argc, char** argv) {
    SampleApp app("overdraw",
                  "Supersampling by overdrawing: render K x larger, filter down (book 10.2.1)");
    int factor = 4;
    std::string filter_name = "box";
    app.cli()
        .add_option("--factor", factor, "supersamples per pixel per axis (K)")
        ->capture_default_str()
        ->check(IntegerIn(1, 64));
    app.cli()
        .add_option("--filter", filter_name, "reconstruction filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"box", "tent", "gaussian"}));

    app.cli().footer("Without --scene or --builtin: the built-in scene 'wedges'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("wedges"); });
        const Filter filter = filter_from_name(filter_name);
        // Refused before any GL work (SampleApp::context): more memory than the process may
        // have, or a big target the driver cannot hold.
        const int apron = apron_pixels(filter);
        const int big_w = (scene.width + 2 * apron) * factor;
        const int big_h = (scene.height + 2 * apron) * factor;
        // GL memory per output pixel: the big RGBA8 target and its depth (8 bytes per
        // supersample), the RGBA32F result and its float read-back.
        const double big_pixels = double(big_w) * big_h / (double(scene.width) * scene.height);
        const FrameNeeds needs{big_w, big_h, 8.0 * big_pixels + 32.0, scene.width, scene.height};
        auto ctx = app.context(scene, needs);

        Outcome out;
        out.technique = "overdraw";
        out.settings = {{"factor", factor}, {"filter", filter_name}};
        out.samples_per_pixel = factor * factor;
        // Alive to the end: the scene renderers put back the program current before them.
        Overdraw technique(*ctx, scene, filter, factor);
        out.frame_ms = app.time_frames([&] { out.image = technique.render_frame(); });

        app.set_reference(out, scene, filter);
        // The big window is an FBO: the fill rule is measured in one.
        if (auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed)) {
            // GL snaps the big window's vertices to 1/2^b of a big pixel (b measured: 8 on
            // llvmpipe, 0 = unsnapped on softpipe): 1/(2^b K) of an output pixel.
            if (eo->subpixel_bits > 0)
                eo->subpixel_scale = std::ldexp(1.0, eo->subpixel_bits) * factor;
            out.prediction = ref::render_emulated(scene, supersample_grid(factor, filter), *eo);
        }

        return app.finish(out, scene, *ctx);
    });
}
