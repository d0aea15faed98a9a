#include "multisample/technique.h"

#include "accum_jitter/technique.h"
#include "core/errors.h"
#include "gl/context.h"
#include "gl/functions.h"
#include "scene/jitter.h"

namespace aa::multisample {

Filter resolve_filter(const std::string& resolve) {
    return resolve == "blit" ? Filter::box() : filter_from_name(resolve);
}

namespace {

Scene without_primitives(const Scene& scene) {
    Scene view = scene;
    view.primitives.clear();
    return view;
}

// The smooth flags while multisampling: the spec makes GL_LINE_SMOOTH, GL_POLYGON_SMOOTH and
// GL_POINT_SMOOTH have no effect while GL_MULTISAMPLE is on and the target has samples, and
// flags enabled and disabled again must leave nothing behind (Mesa clears them in its
// rasterizer state while multisampling: st_atom_rasterizer.c).
void smooth_flags(const gl::Functions& gl, bool on) {
    for (GLenum flag : {GL_LINE_SMOOTH, GL_POLYGON_SMOOTH, GL_POINT_SMOOTH})
        (on ? gl.Enable : gl.Disable)(flag);
}

// The context, once it grants the samples asked (checked before anything is uploaded).
gl::Context& granting(gl::Context& ctx, int samples) {
    const int max_samples = gl::max_samples(ctx);
    if (samples > 1 && samples > max_samples)
        throw Unavailable("--samples " + std::to_string(samples) +
                          ": the driver's GL_MAX_SAMPLES is " + std::to_string(max_samples));
    return ctx;
}

} // namespace

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : ctx_(ctx), scene_(without_primitives(scene)), settings_(s),
      filter_(resolve_filter(s.resolve)),
      view_(widened_projection(scene.projection, filter_.apron_px(), scene.width,
                               scene.height)),
      renderer_(granting(ctx, s.samples), scene) {
    const int apron = filter_.apron_px();
    const bool shader_resolve = s.resolve != "blit";
    msaa_.emplace(ctx, gl::FramebufferConfig{.width = scene.width + 2 * apron,
                                             .height = scene.height + 2 * apron,
                                             .samples = s.samples,
                                             .color = gl::ColorFormat::RGBA8,
                                             .depth = true,
                                             .color_texture = shader_resolve});
    positions_ = gl::sample_positions(*msaa_);
    if (shader_resolve)
        shader_.emplace(ctx, filter_, positions_, scene.width, scene.height);
    else
        resolved_.emplace(ctx, gl::FramebufferConfig{.width = scene.width,
                                                     .height = scene.height,
                                                     .samples = 1,
                                                     .color = gl::ColorFormat::RGBA8,
                                                     .depth = false});
    if (s.sample_shading && !ctx.gl().MinSampleShading)
        throw Unavailable("--sample-shading: glMinSampleShading (GL 4.0) is missing");
    offsets_ =
        s.passes > 1 ? s.pass_offsets(positions_, s.passes) : std::vector<glm::dvec2>{{0.0, 0.0}};
    // Pass k moves the image by offset k: as a sample of accum_jitter's loop, at 0.5 - offset.
    for (const glm::dvec2& offset : offsets_)
        passes_.push_back({glm::dvec2(0.5) - offset, 1.0 / s.passes, 0.0});
    // The best float path the context has (auto: no accumulation buffer was asked for).
    if (s.passes > 1) accum_.emplace(ctx, gl::AccumPath::Auto, scene.width, scene.height);
}

// [technique]
// One pass into the multisampled target, with the coverage controls and smooth flags the
// settings ask for around the draw.
void Technique::draw_multisampled(const glm::dmat4& projection) {
    const gl::Functions& gl = ctx_.gl();
    msaa_->bind();
    gl.Enable(GL_MULTISAMPLE);
    renderer_.clear(scene_);
    if (settings_.smooth_flags != "off") smooth_flags(gl, true);
    if (settings_.smooth_flags == "before") smooth_flags(gl, false);
    const CoverageControls& c = settings_.controls;
    if (c.sample_mask) {
        gl.Enable(GL_SAMPLE_MASK);
        gl.SampleMaski(0, GLbitfield(*c.sample_mask));
    }
    if (c.sample_coverage) {
        gl.Enable(GL_SAMPLE_COVERAGE);
        gl.SampleCoverage(GLfloat(*c.sample_coverage), GL_FALSE);
    }
    if (c.alpha_to_coverage) gl.Enable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    if (settings_.sample_shading) {
        gl.Enable(GL_SAMPLE_SHADING);
        gl.MinSampleShading(1.0f); // every sample shaded at its own position
    }
    if (settings_.surface)
        settings_.surface(msaa_->width(), msaa_->height());
    else
        renderer_.draw(projection);
    if (settings_.sample_shading) gl.Disable(GL_SAMPLE_SHADING); // GL 4.0: unknown to softpipe
    gl.Disable(GL_SAMPLE_MASK);
    gl.Disable(GL_SAMPLE_COVERAGE);
    gl.Disable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    smooth_flags(gl, false);
}

Image Technique::frame() {
    const gl::Functions& gl = ctx_.gl();
    const int w = scene_.width, h = scene_.height;
    if (accum_) { // K jittered multisampled passes, each resolved into the pass and accumulated
        accum_jitter::accumulate_jittered(
            *accum_, scene_, passes_, [&](const glm::dmat4& jittered, const WeightedSample&) {
                GLint pass_target = 0; // the accumulator's, bound by its begin_pass
                gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &pass_target);
                draw_multisampled(jittered);
                gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa_->id());
                gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(pass_target));
                gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            });
        ctx_.check();
        return accum_->result(); // glAccum(GL_RETURN, 1)
    }
    draw_multisampled(view_.matrix());
    if (shader_) { // the filter-weighted sum over the samples of the pixel's neighbourhood
        shader_->resolve(*msaa_);
        return shader_->read();
    }
    // The blit: every pixel's samples averaged into the single-sampled target.
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa_->id());
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved_->id());
    gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    ctx_.check();
    return resolved_->read_rgba();
}
// [/technique]

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

} // namespace aa::multisample
