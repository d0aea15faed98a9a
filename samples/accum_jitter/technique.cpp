#include "accum_jitter/technique.h"

#include "gl/context.h"
#include "patterns/patterns.h"
#include "scene/jitter.h"

namespace aa::accum_jitter {

std::vector<WeightedSample> weighted_passes(const Settings& s) {
    return weighted_samples(make_pattern(s.pattern, s.samples, s.seed), filter_from_name(s.filter));
}

namespace {

// The renderer needs the primitives; the loop only the projection and the window.
Scene without_primitives(const Scene& scene) {
    Scene view = scene;
    view.primitives.clear();
    return view;
}

} // namespace

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : scene_(without_primitives(scene)), passes_(weighted_passes(s)), renderer_(ctx, scene),
      accum_(ctx, s.accum, scene.width, scene.height) {}

// [technique]
void accumulate_jittered(gl::Accumulator& accum, const Scene& scene,
                         std::span<const WeightedSample> samples, const DrawPass& draw) {
    accum.reset(); // glClear(GL_ACCUM_BUFFER_BIT)
    for (const WeightedSample& s : samples) {
        // Pixel (i, j) samples its centre: shift the image so that it sees (i, j) + position,
        // by moving the glFrustum / glOrtho window the other way.
        const Projection jittered = jittered_projection(
            scene.projection, shift_for_sample_position(s.position), scene.width, scene.height);
        accum.begin_pass();
        draw(jittered.matrix(), s); // glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT); draw
        accum.add(s.weight);        // glAccum(GL_ACCUM, weight)
    }
}

Image Technique::frame() {
    accumulate_jittered(accum_, scene_, passes_, [&](const glm::dmat4& jittered, const auto&) {
        renderer_.clear(scene_);
        renderer_.draw(jittered);
    });
    return accum_.result(); // glAccum(GL_RETURN, 1.0)
}
// [/technique]

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

} // namespace aa::accum_jitter
