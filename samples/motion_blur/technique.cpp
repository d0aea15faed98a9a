#include "motion_blur/technique.h"

#include "accum_jitter/technique.h"
#include "core/errors.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "scene/motion_parts.h"

namespace aa::motion_blur {

StaticOpt parse_static_opt(const std::string& name) {
    if (name == "none") return StaticOpt::None;
    if (name == "accum") return StaticOpt::Accum;
    if (name == "restore") return StaticOpt::Restore;
    throw BadInput("--static-opt: expected none, accum or restore, got '" + one_line(name, 40) +
                   "'");
}

std::string to_string(StaticOpt opt) {
    return opt == StaticOpt::None ? "none" : opt == StaticOpt::Accum ? "accum" : "restore";
}

std::vector<WeightedSample> box_time_samples(int n) {
    std::vector<WeightedSample> out;
    for (int k = 0; k < n; ++k)
        out.push_back({{0.5, 0.5}, double(k + 1) / n - double(k) / n, (k + 0.5) / n});
    return out;
}

TimeLoop::TimeLoop(gl::Context& ctx, const Scene& scene, StaticOpt opt, gl::Accumulator& accum)
    : ctx_(ctx), scene_(scene), opt_(opt), accum_(accum) {
    scene_.primitives.clear();
    if (opt == StaticOpt::None) {
        full_ = std::make_unique<gl::SceneRenderer>(ctx, scene);
        return;
    }
    static_ = std::make_unique<gl::SceneRenderer>(ctx, motion_part(scene, false));
    moving_ = std::make_unique<gl::SceneRenderer>(
        ctx, opt == StaticOpt::Accum ? moving_on_black(scene) : motion_part(scene, true));
    if (opt == StaticOpt::Restore)
        saved_ = std::make_unique<gl::Framebuffer>(
            ctx, gl::FramebufferConfig{scene.width, scene.height, 1, gl::ColorFormat::RGBA8, true,
                                       false});
}

TimeLoop::~TimeLoop() = default;

// Colour and depth of the saved static scene into the pass's target (bound for drawing by
// begin_pass). Both have RGBA8 colour and a depth24/stencil8 depth (or the OSMesa default
// framebuffer's 24/8), as a depth blit needs.
void TimeLoop::restore_static() {
    const gl::Functions& gl = ctx_.gl();
    GLint draw = 0;
    gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, saved_->id());
    gl.BlitFramebuffer(0, 0, scene_.width, scene_.height, 0, 0, scene_.width, scene_.height,
                       GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(draw));
    ctx_.check();
}

// [technique]
void TimeLoop::accumulate(std::span<const WeightedSample> samples) {
    const glm::dmat4 centre = scene_.projection.matrix();
    if (opt_ != StaticOpt::None)
        for (const WeightedSample& s : samples)
            if (s.position != glm::dvec2(0.5))
                throw BadInput("--static-opt " + to_string(opt_) +
                               ": the static scene is drawn once, at the pixel centres, so "
                               "time samples must be taken there too");
    switch (opt_) {
    case StaticOpt::None: // every time sample redraws the scene, jittered by its position
        accum_jitter::accumulate_jittered(accum_, scene_, samples,
                                          [&](const glm::dmat4& jittered, const WeightedSample& s) {
                                              full_->clear();
                                              full_->draw(jittered, s.time);
                                          });
        return;
    case StaticOpt::Accum: // the book's three steps
        accum_.reset();
        accum_.begin_pass();
        static_->clear();
        static_->draw(centre);
        accum_.load(1.0); // 1. glAccum(GL_LOAD, 1.0): the static scene
        for (const WeightedSample& s : samples) {
            accum_.begin_pass();
            moving_->clear(); // to its own background: transparent black
            moving_->draw(centre, s.time);
            accum_.add(s.weight); // 2. glAccum(GL_ACCUM, w_k): the moving part on black
        }
        return; // 3. glAccum(GL_RETURN, 1.0) is frame()'s accum.result()
    case StaticOpt::Restore:
        accum_.reset();
        saved_->bind(); // the static colour and depth, drawn once per frame
        static_->clear();
        static_->draw(centre);
        for (const WeightedSample& s : samples) {
            accum_.begin_pass();
            restore_static(); // glBlitFramebuffer of the saved colour and depth
            moving_->draw(centre, s.time);
            accum_.add(s.weight); // glAccum(GL_ACCUM, w_k)
        }
        return;
    }
}

Image Technique::frame() {
    loop_.accumulate(settings_.time_samples);
    return accum_.result(); // glAccum(GL_RETURN, 1.0)
}
// [/technique]

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : settings_(s), accum_(ctx, s.accum, scene.width, scene.height),
      loop_(ctx, scene, s.static_opt, accum_) {}

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

} // namespace aa::motion_blur
