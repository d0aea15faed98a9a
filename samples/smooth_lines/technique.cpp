// smooth_lines: antialiased lines and points by coverage as alpha (book 10.4); technique.h.
#include "smooth_lines/technique.h"

#include "core/errors.h"
#include "gl/functions.h"

#include <algorithm>
#include <cstdio>

namespace aa::smooth_lines {
namespace {

SmoothRanges smooth_ranges(gl::Context& ctx, const Scene& scene) {
    SmoothRanges r;
    ctx.gl().GetFloatv(GL_SMOOTH_LINE_WIDTH_RANGE, r.lines);
    ctx.gl().GetFloatv(GL_SMOOTH_POINT_SIZE_RANGE, r.points);
    ctx.check();
    for (std::size_t k = 0; k < scene.primitives.size(); ++k) {
        const Primitive& p = scene.primitives[k];
        if (p.type == PrimitiveType::Triangle) continue;
        const bool is_line = p.type == PrimitiveType::Line;
        const double v = is_line ? p.width : p.size;
        const float* range = is_line ? r.lines : r.points;
        if (v >= range[0] && v <= range[1]) continue;
        if (r.clamped++ == 0) {
            char buf[256];
            std::snprintf(buf, sizeof buf, "primitives[%zu].%s %g outside %s [%g, %g]", k,
                          is_line ? "width" : "size", v,
                          is_line ? "GL_SMOOTH_LINE_WIDTH_RANGE" : "GL_SMOOTH_POINT_SIZE_RANGE",
                          double(range[0]), double(range[1]));
            r.first = buf;
        }
    }
    return r;
}

// The caps probe's measured smoothing (not the driver's word) and the smooth size ranges.
std::string blocker_of(const gl::Caps& caps, const SmoothRanges& ranges, const Scene& scene) {
    bool has_points = false, has_lines = false;
    for (std::size_t k = 0; k < scene.primitives.size(); ++k) {
        const Primitive& p = scene.primitives[k];
        if (p.caps != LineCap::Butt)
            return "primitives[" + std::to_string(k) + "] has " + cap_name(p.caps) +
                   " caps, which GL_LINES do not draw: no driver check";
        (p.type == PrimitiveType::Point ? has_points : has_lines) |=
            p.type != PrimitiveType::Triangle;
    }
    if (has_lines && !caps.line_smooth.fractional())
        return "GL_LINE_SMOOTH gives no fractional coverage on this driver (caps probe)";
    if (has_points && !caps.point_smooth.fractional())
        return "GL_POINT_SMOOTH draws hard-edged points on this driver (caps probe: " +
               std::to_string(caps.point_smooth.covered_pixels) +
               " pixels covered, none partially): no driver point check";
    if (ranges.clamped)
        return std::to_string(ranges.clamped) +
               " sizes lie outside the driver's smooth ranges (clamped): no driver check";
    return "";
}

} // namespace

GLenum smooth_hint(const std::string& h) {
    return h == "fastest" ? GL_FASTEST : h == "nicest" ? GL_NICEST : GL_DONT_CARE;
}

Scene stroke_scene(const Scene& scene, std::span<const std::size_t> sources) {
    Scene s = scene;
    s.primitives.clear();
    for (std::size_t k : sources)
        s.primitives.push_back(scene.primitives[k]);
    s.depth_test = true;
    return s;
}

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& settings,
                     std::span<const WindowStroke> strokes)
    : ctx_(ctx), scene_(scene), settings_(settings), caps_(gl::probe_caps(ctx)),
      ranges_(smooth_ranges(ctx, scene)), driver_blocker_(blocker_of(caps_, ranges_, scene)) {
    // auto: the driver where the probe measured smooth coverage for what the scene has and
    // every size is in its range; else the exact-coverage shader.
    use_shader_ =
        settings.coverage == "shader" || (settings.coverage == "auto" && !driver_blocker_.empty());
    std::vector<WindowStroke> order(strokes.begin(), strokes.end());
    if (settings.reverse) std::reverse(order.begin(), order.end());
    for (WindowStroke w : order) {
        const float* range = w.stroke.is_line ? ranges_.lines : ranges_.points;
        w.stroke.size = std::clamp(w.stroke.size, range[0], range[1]);
        strokes_.push_back(w.stroke);
        sources_.push_back(w.source);
    }
    Scene triangles = scene;
    std::erase_if(triangles.primitives,
                  [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
    opaque_ = std::make_unique<gl::SceneRenderer>(ctx, triangles);
    driver_ = std::make_unique<gl::SmoothStrokes>(ctx, strokes_, scene.width, scene.height);
    if (use_shader_) {
        // The same strokes in the same order from object space (SceneRenderer clips and
        // projects in double as for the triangles); near/far clipping is the shader's own.
        sources_.clear();
        for (std::size_t k = 0; k < scene.primitives.size(); ++k)
            if (scene.primitives[k].type != PrimitiveType::Triangle) sources_.push_back(k);
        if (settings.reverse) std::reverse(sources_.begin(), sources_.end());
        shaded_ = std::make_unique<gl::SceneRenderer>(ctx, stroke_scene(scene, sources_),
                                                      gl::Shading::Coverage);
    }
    target_ = std::make_unique<gl::Framebuffer>(
        ctx, gl::FramebufferConfig{.width = scene.width,
                                   .height = scene.height,
                                   .samples = 1, // smooth flags are ignored while multisampling
                                   .color = gl::ColorFormat::RGBA8,
                                   .depth = true});
    if (!settings.srgb) return;
    // GL_FRAMEBUFFER_SRGB decodes the destination before blending and encodes the result
    // (clears too): the target's colour becomes a GL_SRGB8_ALPHA8 texture.
    const gl::Functions& gl = ctx.gl();
    gl.GenTextures(1, &srgb_texture_);
    gl.BindTexture(GL_TEXTURE_2D, srgb_texture_);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, scene.width, scene.height, 0, GL_RGBA,
                  GL_UNSIGNED_BYTE, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    target_->bind();
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, srgb_texture_, 0);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Unavailable("--srgb: an GL_SRGB8_ALPHA8 render target is incomplete here");
    ctx.check();
}

Technique::~Technique() {
    if (srgb_texture_) ctx_.gl().DeleteTextures(1, &srgb_texture_);
}

double Technique::drawn_size(std::size_t k) const {
    const Primitive& p = scene_.primitives[sources_[k]];
    if (use_shader_) return p.type == PrimitiveType::Line ? p.width : p.size;
    return double(strokes_[k].size);
}

void Technique::draw_strokes() {
    use_shader_ ? shaded_->draw() : driver_->draw();
}

void Technique::draw_stroke(std::size_t k) {
    driver_->draw_one(k);
}

// [technique]
Image Technique::frame() {
    const gl::Functions& gl = ctx_.gl();
    target_->bind();
    if (settings_.srgb) gl.Enable(GL_FRAMEBUFFER_SRGB);
    opaque_->clear(scene_); // the background, depth 1
    opaque_->draw();        // opaque geometry first, writing depth

    if (!use_shader_) { // the shader computes the coverage itself
        gl.Enable(GL_LINE_SMOOTH);
        gl.Enable(GL_POINT_SMOOTH);
    }
    gl.Hint(GL_LINE_SMOOTH_HINT, smooth_hint(settings_.hint));
    gl.Hint(GL_POINT_SMOOTH_HINT, smooth_hint(settings_.hint));
    gl.Enable(GL_BLEND); // coverage arrives as alpha
    gl.BlendFunc(GL_SRC_ALPHA, settings_.blend == "add" ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_DEPTH_TEST); // hidden by the opaque geometry...
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(settings_.depth_mask ? GL_TRUE : GL_FALSE); // ...but not by one another
    draw_strokes();                                          // the lines and points, in draw order

    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_POINT_SMOOTH);
    gl.Disable(GL_LINE_SMOOTH);
    ctx_.check();
    if (settings_.srgb) gl.Disable(GL_FRAMEBUFFER_SRGB);
    return target_->read_rgba();
}
// [/technique]

Image render(gl::Context& ctx, const Scene& scene, const Settings& settings,
             std::span<const WindowStroke> strokes) {
    return Technique(ctx, scene, settings, strokes).frame();
}

} // namespace aa::smooth_lines
