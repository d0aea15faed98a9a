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
//   msaa    the fraction of the pixel's N samples the polygon covers, as alpha: each polygon's
//           coverage rasterised alone into an N-sample target, resolved to k/N, then blended
//           with that alpha (MaskCoverage below);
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

#include <algorithm>
#include <cmath>
#include <optional>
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
    // A round-capped line is three window parts (a union): this sample draws and blends each
    // window primitive on its own, which would count their overlaps twice.
    for (const ref::WindowPrimitive& w : all.primitives)
        if (w.continues)
            throw Unavailable("primitives[" + std::to_string(w.source) +
                              "] has round caps (a union of parts): polygon_smooth blends each "
                              "window shape on its own");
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

// --coverage msaa: the book's remark that implementations "translate the coverage mask into an
// alpha coverage value", done in the open. Blending happens per sample in a multisampled
// target, so the mask's share cannot reach a single-sampled blend from one draw (writing one
// sample per pixel through gl_SampleMask fails: the mask is ANDed with the fragment's own
// coverage, tried). Instead, per polygon, scissored to its bounding box: (1) the polygon alone
// in white into an N-sample target cleared to 0, (2) a blit resolves it to k/N per pixel,
// (3) a pass over the box blends colour with alpha = colour alpha x k/N into the RGBA8 target.
// Correct by construction, and slow: three passes per polygon. Discs are drawn in step (1) as
// 64-gons (their edge within 1.2e-3 r px of the circle, far below one sample's 1/N).
class MaskCoverage {
  public:
    MaskCoverage(gl::Context& ctx, const ref::WindowScene& window, int samples)
        : ctx_(ctx), width_(window.width), height_(window.height),
          cover_(ctx, {.width = width_, .height = height_, .samples = samples, .depth = false}),
          resolved_(ctx,
                    {.width = width_, .height = height_, .depth = false, .color_texture = true}),
          fill_(ctx, {kFillVertex, "", kFillFragment}, kFillAttributes, 1),
          blend_(ctx, {gl::FullscreenPass::vertex_shader(), "", kCoverageBlendFragment}), vao_(ctx),
          pass_(ctx) {
        std::vector<float> xy;
        for (const ref::WindowPrimitive& p : window.primitives) {
            std::vector<glm::dvec2> poly = p.polygon;
            if (p.shape == ref::WindowPrimitive::Shape::Disc) {
                poly.clear();
                for (int k = 0; k < 64; ++k) {
                    const double a = 2 * 3.14159265358979323846 * k / 64;
                    poly.push_back(p.center + p.radius * glm::dvec2(std::cos(a), std::sin(a)));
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

    // Blends every polygon, in order, into `target` (bound state as render_frame leaves it:
    // the blend function is the caller's).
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

// The background as the last polygon: the whole window in its colour, alpha 1.
// --coverage msaa asks for this many samples (the driver may grant fewer: llvmpipe 4).
constexpr int kMaskSamples = 8;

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
        const bool msaa = coverage_name == "msaa";
        if (msaa && app.options().check)
            throw BadInput("--check with --coverage msaa: the saturate model has exact areas, "
                           "not k/N of the driver's samples, so nothing predicts this path");
        // The order first: a scene it cannot sort is bad input, before any GL work.
        const DrawOrder order = draw_order(scene, saturate, unsorted);

        // GL memory per pixel (from the formats): the RGBA8 target and its float read-back.
        // msaa: its N-sample coverage target (4 B a sample, N <= kMaskSamples) and resolve.
        const FrameNeeds needs{scene.width, scene.height,
                               4.0 + 16.0 + (msaa ? 4.0 * kMaskSamples + 4.0 : 0.0), 0, 0};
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
        std::optional<MaskCoverage> mask;
        if (msaa) {
            const int n = std::min(kMaskSamples, gl::max_samples(*ctx));
            if (n < 2) throw Unavailable("--coverage msaa: GL_MAX_SAMPLES is " + std::to_string(n));
            mask.emplace(*ctx, order.window, n);
        }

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
            if (mask)
                mask->draw(target);
            else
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
        if (mask) out.settings["msaa_samples"] = mask->samples();
        out.samples_per_pixel = 1;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The ideal image (exact box), and what a correct GL gives with exact coverage, this
        // order and this blend into RGBA8: the saturate model (reference/saturate.h).
        app.set_reference(out, scene, Filter::box());
        if (!driver && !msaa) // (msaa: k/N coverage, which the saturate model does not model)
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
