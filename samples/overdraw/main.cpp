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
// centres lie within the filter's support, weighted by the filter, and divides by the weights.
const char* kFilterVertex = R"(#version 330
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
})";

const char* kFilterFragment = R"(#version 330
uniform sampler2D supersamples; // (W + 2A) K x (H + 2A) K texels, fetched without filtering
uniform int factor;             // K supersamples per pixel per axis
uniform int apron;              // A extra pixels rendered on every side
uniform int kind;               // 0 box, 1 tent, 2 Gaussian
uniform float radius, sigma;    // filter support and Gaussian width, in output pixels
out vec4 colour;

float profile(float d) {
    d = abs(d);
    if (d > radius) return 0.0;
    if (kind == 0) return 1.0;
    if (kind == 1) return radius - d;
    float s2 = 2.0 * sigma * sigma;
    return max(0.0, exp(-d * d / s2) - exp(-radius * radius / s2));
}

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

// The scene as the K-times-larger window must draw it: line widths and point sizes are in
// pixels, so they grow by K too.
Scene scaled_for_overdraw(Scene scene, int factor) {
    for (Primitive& p : scene.primitives) {
        p.width *= factor;
        p.size *= factor;
    }
    return scene;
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
        const int apron = filter.kind == FilterKind::Box ? 0 : int(std::ceil(filter.radius));
        const int big_w = (scene.width + 2 * apron) * factor;
        const int big_h = (scene.height + 2 * apron) * factor;

        // GL memory per output pixel: the big RGBA8 target and its depth (8 bytes per
        // supersample), the RGBA32F result and its float read-back.
        const double big_pixels = double(big_w) * big_h / (double(scene.width) * scene.height);
        const FrameNeeds needs{big_w, big_h, 8.0 * big_pixels + 32.0, scene.width, scene.height};
        app.require_memory(scene, needs);
        app.require_frame(needs);
        auto ctx = app.context(scene);

        const Scene big_scene = scaled_for_overdraw(scene, factor);
        gl::SceneRenderer renderer(*ctx, big_scene);
        gl::Framebuffer big(*ctx, {big_w, big_h, 1, gl::ColorFormat::RGBA8, true, true});
        gl::Framebuffer result(*ctx,
                               {scene.width, scene.height, 1, gl::ColorFormat::RGBA32F, false});
        gl::Program downsample(*ctx, {kFilterVertex, "", kFilterFragment});
        const Projection widened =
            widened_projection(scene.projection, apron, scene.width, scene.height);
        const auto& gl = ctx->gl();
        unsigned vao = 0;
        gl.GenVertexArrays(1, &vao);

        // --- The technique: draw big, then filter down with a texture pass. ---
        auto render_frame = [&] {
            big.bind();
            renderer.clear();
            renderer.draw(widened.matrix());
            result.bind();
            downsample.use();
            gl.ActiveTexture(GL_TEXTURE0);
            gl.BindTexture(GL_TEXTURE_2D, big.color_texture());
            gl.Uniform1i(downsample.uniform("supersamples"), 0);
            gl.Uniform1i(downsample.uniform("factor"), factor);
            gl.Uniform1i(downsample.uniform("apron"), apron);
            gl.Uniform1i(downsample.uniform("kind"), int(filter.kind));
            gl.Uniform1f(downsample.uniform("radius"), float(filter.radius));
            gl.Uniform1f(downsample.uniform("sigma"), float(filter.sigma));
            gl.BindVertexArray(vao);
            gl.DrawArrays(GL_TRIANGLES, 0, 3);
            gl.BindVertexArray(0);
            ctx->check();
            return result.read_rgba();
        };
        // ------------------------------------------------------------------------

        Outcome out;
        out.technique = "overdraw";
        out.settings = {{"factor", factor}, {"filter", filter_name}};
        out.samples_per_pixel = factor * factor;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });
        gl.DeleteVertexArrays(1, &vao);

        app.set_reference(out, scene, filter);
        if (auto eo = app.emulation(*ctx, false, ref::Geometry::Fixed)) {
            // GL snaps the big window's vertices to 1/256 of a big pixel: 1/(256 K) of an
            // output pixel.
            eo->subpixel_scale = 256.0 * factor;
            out.prediction = ref::render_emulated(scene, supersample_grid(factor, filter), *eo);
        }

        return app.finish(out, scene, *ctx);
    });
}
