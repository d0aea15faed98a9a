// polygon_smooth — polygon antialiasing with GL_SRC_ALPHA_SATURATE (book section 10.6).
//
// One pass. Each polygon's fragment carries its coverage of the pixel as alpha; the target
// keeps destination alpha (an RGBA8 FBO), cleared to 0. With the polygons drawn FRONT TO BACK
// and the blend (GL_SRC_ALPHA_SATURATE, GL_ONE), a fragment adds f * colour with
// f = min(coverage, 1 - destination alpha), and destination alpha grows by the coverage: each
// polygon gets the share of the pixel the ones in front of it left. The background is drawn
// last, a window-filling polygon of alpha 1 that takes what is left. Depth test off.
//
// Where the coverage comes from (--coverage):
//   driver  GL_POLYGON_SMOOTH with GL_NICEST, as the book has it (SKIP when the caps probe
//           measures no fractional pixel: llvmpipe accepts the flag and ignores it);
//   msaa    the fraction of the pixel's samples the polygon covers, bits of gl_SampleMaskIn / N
//           (not in this version: SKIP saying so);
// --outline is the book's other variant: aliased polygons outlined with antialiased lines.
//   shader  the exact area of the pixel inside the polygon (gl/coverage_shader.h) over a
//           conservatively enlarged footprint;
//   auto    driver where the probe measures fractional coverage, else shader.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "gl/shader.h"
#include "reference/depth_order.h"
#include "reference/reference.h"
#include "reference/saturate.h"
#include "scene/builtin.h"

#include <cmath>
#include <string>
#include <vector>

using namespace aa;

namespace {

// GL_POLYGON_SMOOTH measured as the caps probe measures it (gl/caps.h): a slanted white
// triangle (the built-in 'edge') over black with (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) blending in
// a single-sampled RGBA8 target; pixels strictly between 0 and 1 are fractional coverage.
struct DriverProbe {
    int covered = 0, partial = 0;
};

DriverProbe probe_polygon_smooth(gl::Context& ctx) {
    const Scene edge = builtin_scene("edge");
    gl::Framebuffer fb(ctx, {.width = edge.width, .height = edge.height, .depth = false});
    gl::SceneRenderer renderer(ctx, edge, gl::Shading::PlainBlended);
    const gl::Functions& gl = ctx.gl();
    fb.bind();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_POLYGON_SMOOTH);
    gl.Hint(GL_POLYGON_SMOOTH_HINT, GL_NICEST);
    renderer.draw();
    gl.Disable(GL_POLYGON_SMOOTH);
    gl.Disable(GL_BLEND);
    ctx.check();
    const Image img = fb.read_rgba();
    DriverProbe p;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float v = img.at(x, y).r;
            p.covered += v > 0;
            p.partial += v > 0 && v < 1;
        }
    return p;
}

// The primitives in the order they are drawn, as a window scene (for the model) and as a
// scene (for GL): front to back for saturate, back to front for over, or the file's order.
struct DrawOrder {
    ref::WindowScene window;
    Scene scene;
    std::string name;
    ref::DepthOrder depth;
};

DrawOrder draw_order(const Scene& scene, bool saturate, bool unsorted) {
    DrawOrder d;
    const ref::WindowScene all = ref::to_window(scene);
    d.window = all;
    d.window.primitives.clear();
    d.window.depth_test = false;
    d.scene = scene;
    d.scene.primitives.clear();
    d.scene.depth_test = false; // the order does the hiding now
    std::vector<std::size_t> order;
    if (unsorted) {
        for (std::size_t k = 0; k < all.primitives.size(); ++k)
            order.push_back(k);
        d.name = "file";
    } else {
        d.depth = ref::front_to_back_order(all); // BadInput on cyclic overlap
        order = d.depth.front_to_back;
        if (!saturate) std::reverse(order.begin(), order.end());
        d.name = saturate ? "front-to-back" : "back-to-front";
    }
    for (std::size_t k : order) {
        d.window.primitives.push_back(all.primitives[k]);
        d.scene.primitives.push_back(scene.primitives[all.primitives[k].source]);
    }
    return d;
}

// The background as the last polygon: the whole window in its colour, alpha 1.
const char* kBackgroundFragment = R"(#version 330
uniform vec4 u_color;
out vec4 frag_color;
void main() { frag_color = u_color; }
)";

// The book's other variant: the polygons drawn aliased in the file's order (with the scene's
// own depth test), then every triangle's edges drawn over them as 1-pixel antialiased lines
// (exact coverage, OVER blending, in the file's order, no depth test), and the scene's lines
// and points drawn antialiased the same way. No destination alpha, no sort.
Scene outline_scene(const Scene& scene) {
    Scene s = scene;
    s.primitives.clear();
    s.depth_test = false;
    for (const Primitive& p : scene.primitives) {
        if (p.type != PrimitiveType::Triangle) {
            s.primitives.push_back(p);
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            Primitive edge = p;
            edge.type = PrimitiveType::Line;
            edge.vertices = {p.vertices[std::size_t(k)], p.vertices[std::size_t((k + 1) % 3)]};
            edge.width = 1.0;
            s.primitives.push_back(edge);
        }
    }
    return s;
}

int run_outline(SampleApp& app, const Scene& scene) {
    const FrameNeeds needs{scene.width, scene.height, 4.0 + 4.0 + 16.0, 0, 0};
    auto ctx = app.context(scene, needs);
    gl::Framebuffer target(*ctx, {.width = scene.width,
                                  .height = scene.height,
                                  .color = gl::ColorFormat::RGBA8,
                                  .depth = scene.depth_test});
    gl::SceneRenderer fill(*ctx, scene);
    gl::SceneRenderer outlines(*ctx, outline_scene(scene), gl::Shading::Coverage);
    const gl::Functions& gl = ctx->gl();
    auto render_frame = [&] {
        target.bind();
        fill.clear(scene);
        fill.draw(); // aliased
        gl.Enable(GL_BLEND);
        gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        outlines.draw();
        gl.Disable(GL_BLEND);
        ctx->check();
        return target.read_rgba();
    };
    Outcome out;
    out.technique = "polygon_smooth";
    out.settings = {{"outline", true}, {"order", "file"}, {"outline_width_px", 1.0}};
    out.frame_ms = app.time_frames([&] { out.image = render_frame(); });
    app.set_reference(out, scene, Filter::box()); // no model of this variant: no prediction
    return app.finish(out, scene, *ctx);
}

} // namespace

int main(int argc, char** argv) {
    SampleApp app("polygon_smooth",
                  "Polygon antialiasing with SRC_ALPHA_SATURATE, front to back (book 10.6)");
    std::string blend_name = "saturate", coverage_name = "auto";
    bool unsorted = false, outline = false;
    app.cli()
        .add_option("--blend", blend_name,
                    "saturate: (SRC_ALPHA_SATURATE, ONE) front to back, the book's; over: "
                    "(SRC_ALPHA, ONE_MINUS_SRC_ALPHA) back to front, for the seam study")
        ->capture_default_str()
        ->check(CLI::IsMember({"saturate", "over"}));
    app.cli()
        .add_option("--coverage", coverage_name,
                    "where fragment alpha comes from: driver (GL_POLYGON_SMOOTH), msaa, shader "
                    "(exact area), auto (driver if it measures fractional coverage, else shader)")
        ->capture_default_str()
        ->check(CLI::IsMember({"driver", "msaa", "shader", "auto"}));
    app.cli().add_flag("--unsorted", unsorted,
                       "draw in the file's order instead of sorting (shows what the sort is for)");
    app.cli().add_flag("--outline", outline,
                       "the variant of aliased polygons outlined with 1-pixel antialiased "
                       "lines (OVER, file order; --blend, --coverage, --unsorted do not apply)");

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        const bool saturate = blend_name == "saturate";
        if (outline) return run_outline(app, scene);
        if (coverage_name == "msaa")
            throw Unavailable("--coverage msaa: coverage from gl_SampleMaskIn is not in this "
                              "version");
        // The order first: a scene it cannot sort is bad input, before any GL work.
        const DrawOrder order = draw_order(scene, saturate, unsorted);

        // GL memory per pixel (from the formats): the RGBA8 target and its float read-back.
        const FrameNeeds needs{scene.width, scene.height, 4.0 + 16.0, 0, 0};
        auto ctx = app.context(scene, needs);

        nlohmann::json probe_json;
        std::string coverage_used = coverage_name;
        if (coverage_name == "driver" || coverage_name == "auto") {
            const DriverProbe probe = probe_polygon_smooth(*ctx);
            probe_json = {{"covered_pixels", probe.covered}, {"partial_pixels", probe.partial}};
            const bool fractional = probe.partial > 0;
            if (coverage_name == "driver" && !fractional)
                throw Unavailable("--coverage driver: GL_POLYGON_SMOOTH is accepted and ignored "
                                  "by this driver (caps probe: 0 partial of " +
                                  std::to_string(probe.covered) + " covered pixels)");
            coverage_used = fractional ? "driver" : "shader";
        }
        const bool driver = coverage_used == "driver";

        gl::Framebuffer target(*ctx, {.width = scene.width,
                                      .height = scene.height,
                                      .color = gl::ColorFormat::RGBA8,
                                      .depth = false});
        const gl::Functions& gl = ctx->gl();
        target.bind();
        // Destination alpha, measured: a clear to alpha 0.5 must read back as 128/255.
        gl.ClearColor(0, 0, 0, 0.5f);
        gl.Clear(GL_COLOR_BUFFER_BIT);
        const float alpha = gl::read_rgba(*ctx, 0, 0, 1, 1, gl::ColorFormat::RGBA8).at(0, 0).a;
        if (std::abs(alpha - 128.0f / 255.0f) > 0.5f / 255.0f)
            throw Unavailable("the RGBA8 target keeps no destination alpha (cleared to 0.5, "
                              "read " +
                              std::to_string(alpha) + "): the algorithm needs it");
        gl::SceneRenderer renderer(*ctx, order.scene,
                                   driver ? gl::Shading::PlainBlended : gl::Shading::Coverage);
        gl::FullscreenPass pass(*ctx);
        gl::Program background(*ctx,
                               {gl::FullscreenPass::vertex_shader(), "", kBackgroundFragment});
        const glm::vec4 bg(scene.background);

        // --- The technique: one pass, front to back, saturating destination alpha. ----------
        auto render_frame = [&] {
            target.bind();
            gl.Disable(GL_DEPTH_TEST);
            if (saturate)
                gl.ClearColor(0, 0, 0, 0); // destination alpha: no coverage yet
            else
                gl.ClearColor(bg.r, bg.g, bg.b, bg.a);
            gl.Clear(GL_COLOR_BUFFER_BIT);
            gl.Enable(GL_BLEND);
            if (saturate)
                gl.BlendFunc(GL_SRC_ALPHA_SATURATE, GL_ONE);
            else
                gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE,
                                     GL_ONE_MINUS_SRC_ALPHA); // alpha: coverage of the union
            if (driver) {
                gl.Enable(GL_POLYGON_SMOOTH);
                gl.Hint(GL_POLYGON_SMOOTH_HINT, GL_NICEST);
            }
            renderer.draw();
            if (driver) gl.Disable(GL_POLYGON_SMOOTH);
            if (saturate) { // the background takes what coverage is left
                background.use();
                gl.Uniform4f(background.uniform("u_color"), bg.r, bg.g, bg.b, 1.0f);
                pass.draw();
                gl.UseProgram(0); // no program of ours stays current past its owner
            }
            gl.Disable(GL_BLEND);
            ctx->check();
            return target.read_rgba();
        };
        // ------------------------------------------------------------------------------------

        Outcome out;
        out.technique = "polygon_smooth";
        out.settings = {{"blend", blend_name},
                        {"coverage", coverage_name},
                        {"coverage_used", coverage_used},
                        {"order", order.name},
                        {"sort", unsorted           ? "none"
                                 : scene.depth_test ? "depth (pairwise overlaps, topological)"
                                                    : "reverse painter's"},
                        {"overlapping_pairs", order.depth.overlapping_pairs},
                        {"interpenetrating_pairs", order.depth.interpenetrating_pairs}};
        if (!probe_json.is_null()) out.settings["driver_probe"] = probe_json;
        out.samples_per_pixel = 1;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The ideal image (exact box), and what a correct GL gives with exact coverage, this
        // order and this blend into RGBA8: the saturate model (reference/saturate.h).
        app.set_reference(out, scene, Filter::box());
        if (!driver)
            out.prediction =
                ref::render_saturate(order.window, {.blend = saturate ? ref::CoverageBlend::Saturate
                                                                      : ref::CoverageBlend::Over,
                                                    .quantize_bits = 8,
                                                    .threads = app.options().threads});
        // Tolerance and fraction: the suite's defaults, 2/255 on 99% of the pixels. The
        // model rounds each blend as llvmpipe does to within one step; a pixel blended by
        // many primitives may drift more (README of the sample, "Check").

        return app.finish(out, scene, *ctx);
    });
}
