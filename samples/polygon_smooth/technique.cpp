#include "polygon_smooth/technique.h"

#include "core/errors.h"
#include "gl/functions.h"
#include "polygon_smooth/driver_probe.h"
#include "polygon_smooth/mask_coverage.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

namespace aa::polygon_smooth {
namespace {

// A round-capped line is three window parts (a union): this technique draws and blends each
// window primitive on its own, which would count their overlaps twice.
void refuse_round_caps(const geom::WindowScene& window) {
    for (const geom::WindowPrimitive& w : window.primitives)
        if (w.continues)
            throw Unavailable("primitives[" + std::to_string(w.source) +
                              "] has round caps (a union of parts): polygon_smooth blends each "
                              "window shape on its own");
}

// The msaa path's shapes: the window primitives as drawn.
std::vector<WindowShape> shapes_of(const geom::WindowScene& window) {
    std::vector<WindowShape> shapes;
    for (const geom::WindowPrimitive& w : window.primitives)
        shapes.push_back({{w.polygon.begin(), w.polygon.end()},
                          w.shape == geom::WindowPrimitive::Shape::Disc,
                          w.center,
                          w.radius,
                          w.color});
    return shapes;
}

// The scene's primitives in the draw order, without depth test: the order does the hiding.
Scene in_order(const Scene& scene, const DrawOrder& order) {
    Scene s = scene;
    s.primitives.clear();
    s.depth_test = false;
    for (std::size_t k : order.primitives)
        s.primitives.push_back(scene.primitives.at(k));
    return s;
}

// The background as the last polygon: the whole window in its colour, alpha 1.
const char* kBackgroundFragment = R"(#version 330
uniform vec4 u_color;
out vec4 frag_color;
void main() { frag_color = u_color; }
)";

// The outlined variant's lines: every triangle's three edges as 1-pixel lines.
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

} // namespace

// [technique]
// Sort the polygons front to back (Over: back to front), once: the scene holds still.
DrawOrder sort_primitives(const Scene& scene, const Settings& s) {
    const geom::WindowScene all = geom::to_window(scene);
    refuse_round_caps(all);
    DrawOrder d;
    std::vector<std::size_t> order(all.primitives.size());
    std::iota(order.begin(), order.end(), std::size_t(0)); // the file's order
    if (s.sorted) {
        d.depth = geom::front_to_back_order(all); // by depth planes where shapes overlap
        order = d.depth.front_to_back;
        if (s.blend == Blend::Over) std::reverse(order.begin(), order.end());
        d.name = s.blend == Blend::Saturate ? "front-to-back" : "back-to-front";
    }
    d.window = {all.width, all.height, all.background, false, {}}; // the order does the hiding
    for (std::size_t k : order) {
        d.window.primitives.push_back(all.primitives[k]);
        d.primitives.push_back(all.primitives[k].source);
    }
    return d;
}
// [/technique]

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : Technique(ctx, scene, s, sort_primitives(scene, s)) {}

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s, DrawOrder order)
    : ctx_(ctx), order_(std::move(order)), blend_(s.blend), background_color_(scene.background),
      coverage_used_(resolve(ctx, s.coverage, probe_)),
      target_(ctx, {.width = scene.width,
                    .height = scene.height,
                    .color = gl::ColorFormat::RGBA8,
                    .depth = false}),
      polygons_(ctx, in_order(scene, order_),
                coverage_used_ == Coverage::Driver ? gl::Shading::PlainBlended
                                                   : gl::Shading::Coverage),
      pass_(ctx), background_(ctx, {gl::FullscreenPass::vertex_shader(), "", kBackgroundFragment}) {
    if (coverage_used_ == Coverage::Msaa) {
        const int n = std::min(kMaskSamples, gl::max_samples(ctx));
        if (n < 2) throw Unavailable("--coverage msaa: GL_MAX_SAMPLES is " + std::to_string(n));
        mask_ = std::make_unique<MaskCoverage>(ctx, scene.width, scene.height,
                                               shapes_of(order_.window), n);
    }
    // Destination alpha, measured: a clear to alpha 0.5 must read back as 128/255.
    target_.bind();
    ctx.gl().ClearColor(0, 0, 0, 0.5f);
    ctx.gl().Clear(GL_COLOR_BUFFER_BIT);
    const float alpha = gl::read_rgba(ctx, 0, 0, 1, 1, gl::ColorFormat::RGBA8).at(0, 0).a;
    if (std::abs(alpha - 128.0f / 255.0f) > 0.5f / 255.0f)
        throw Unavailable("the RGBA8 target keeps no destination alpha (cleared to 0.5, read " +
                          std::to_string(alpha) + "): the algorithm needs it");
}

Technique::~Technique() = default;

int Technique::msaa_samples() const {
    return mask_ ? mask_->samples() : 0;
}

// [technique]
Image Technique::frame() {
    const gl::Functions& gl = ctx_.gl();
    const bool saturate = blend_ == Blend::Saturate, driver = coverage_used_ == Coverage::Driver;
    const glm::vec4 bg = background_color_;
    target_.bind();
    gl.Disable(GL_DEPTH_TEST); // the order resolves visibility, with the blend
    if (saturate)
        gl.ClearColor(0, 0, 0, 0); // destination alpha 0: no coverage yet
    else
        gl.ClearColor(bg.r, bg.g, bg.b, bg.a);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    // The polygons in the sorted order (sort_primitives above): polygons_ holds them in it.
    gl.Enable(GL_BLEND);
    if (saturate) // f = min(source alpha, 1 - destination alpha)
        gl.BlendFunc(GL_SRC_ALPHA_SATURATE, GL_ONE);
    else // alpha: the coverage of the union
        gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (driver) { // the coverage as alpha: the driver's, or the exact area (Shading::Coverage)
        gl.Enable(GL_POLYGON_SMOOTH);
        gl.Hint(GL_POLYGON_SMOOTH_HINT, GL_NICEST);
    }
    if (mask_)
        mask_->draw(target_); // k/N of the samples as alpha, polygon by polygon
    else
        polygons_.draw();
    if (driver) gl.Disable(GL_POLYGON_SMOOTH);
    if (saturate) { // the background takes what coverage is left
        background_.use();
        gl.Uniform4f(background_.uniform("u_color"), bg.r, bg.g, bg.b, 1.0f);
        pass_.draw();
        gl.UseProgram(0); // no program of ours stays current past its owner
    }
    gl.Disable(GL_BLEND);
    ctx_.check();
    return target_.read_rgba();
}
// [/technique]

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

Outlined::Outlined(gl::Context& ctx, const Scene& scene)
    : ctx_(ctx), target_(ctx, {.width = scene.width,
                               .height = scene.height,
                               .color = gl::ColorFormat::RGBA8,
                               .depth = scene.depth_test}),
      fill_(ctx, scene), outlines_(ctx, outline_scene(scene), gl::Shading::Coverage) {}

Image Outlined::frame() {
    const gl::Functions& gl = ctx_.gl();
    target_.bind();
    fill_.clear();
    fill_.draw(); // aliased
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    outlines_.draw();
    gl.Disable(GL_BLEND);
    ctx_.check();
    return target_.read_rgba();
}

} // namespace aa::polygon_smooth
