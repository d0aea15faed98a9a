// multisample — full-scene antialiasing by multisampling (book section 10.2.3).
//
// The scene is drawn ONCE into a framebuffer that keeps N colour and depth samples per pixel,
// at positions the driver chooses; a primitive covers each sample it contains, and the
// fragment's colour is stored in every covered sample. The resolve (glBlitFramebuffer into a
// single-sampled target) averages each pixel's samples: a box filter over the pixel. Unlike
// accumulation the geometry is not moved: the samples are.
//
// passes = K > 1 combines multisampling with accumulation (10.2.2, accum_jitter's loop): K
// passes of the N-sample target, each with the image moved by its own sub-pixel offset,
// resolved and accumulated with weight 1/K, so the pixel sees K x N positions: the only way
// past the driver's sample count.
//
// resolve picks the resolve: "blit" (glBlitFramebuffer, the driver's box) or a shader that
// reads every sample of the pixel and of its neighbours (texelFetch on a multisample texture)
// and weights each by the reconstruction filter at its distance from the pixel centre: "box"
// (the blit's filter, as a shader), "tent" or "gaussian" (wider than a pixel). A wide filter
// needs the samples of pixels beyond the window's border, so the scene is drawn with that many
// pixels of apron on every side.
#pragma once

#include "gl/accumulator.h"
#include "gl/framebuffer.h"
#include "gl/msaa_resolve.h"
#include "gl/scene_renderer.h"
#include "image/image.h"
#include "patterns/filter.h"
#include "patterns/weighted_sample.h"
#include "scene/scene.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace aa::multisample {

// The coverage controls of 10.2.3, applied around the scene's draw (clears are not masked):
//   sample_mask M        glSampleMaski(0, M): only the samples whose bit is set are written
//   sample_coverage V    glSampleCoverage(V): the driver covers about V N of the N samples,
//                        which ones being its choice (implementation-defined)
//   alpha_to_coverage    GL_SAMPLE_ALPHA_TO_COVERAGE: the fragment's alpha picks the count
struct CoverageControls {
    std::optional<unsigned> sample_mask;
    std::optional<double> sample_coverage;
    bool alpha_to_coverage = false;

    bool any() const { return sample_mask || sample_coverage || alpha_to_coverage; }
    // Only the mask is predictable: the others leave the choice of samples to the driver.
    bool predictable() const { return !sample_coverage && !alpha_to_coverage; }
};

// The K offsets (pixels) by which the K passes move the image, chosen for the driver's sample
// positions (empty for a single-sampled target).
using PassOffsetChoice =
    std::function<std::vector<glm::dvec2>(const std::vector<glm::vec2>& positions, int passes)>;

struct Settings {
    int samples = 4;               // asked of the driver; 1 = single-sampled
    std::string resolve = "blit";  // blit, box, tent or gaussian
    int passes = 1;                // K; K > 1 resolves by blit
    PassOffsetChoice pass_offsets; // needed for K > 1
    CoverageControls controls;
    // off, during (GL_*_SMOOTH on through the draw) or before (on and off again before it):
    // the spec makes them have no effect while multisampling, so neither may change the image.
    std::string smooth_flags = "off";
    bool sample_shading = false; // GL_SAMPLE_SHADING with glMinSampleShading(1)
    // Drawn over the whole multisampled target (its width x height) instead of the scene: the
    // studies' procedural surfaces. Empty: the scene.
    std::function<void(int width, int height)> surface;
};

// blit and box are the pixel's own box; tent and gaussian the suite's filters.
Filter resolve_filter(const std::string& resolve);

class Technique {
  public:
    // Makes the multisampled target (with the filter's apron), the resolve's target and, for
    // K > 1, the accumulator (the best float path the context has). Unavailable when the driver
    // grants fewer than s.samples samples, or lacks glMinSampleShading for sample shading.
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s);

    // One frame: drawn, resolved (K passes accumulated) and read back.
    Image frame();

    // The driver's sample positions in the pixel (empty when single-sampled).
    const std::vector<glm::vec2>& sample_positions() const { return positions_; }
    const std::vector<glm::dvec2>& pass_offsets() const { return offsets_; }
    const Filter& filter() const { return filter_; }
    gl::AccumPath accum_path() const { return accum_ ? accum_->path() : gl::AccumPath::Auto; }

  private:
    void draw_multisampled(const glm::dmat4& projection);

    gl::Context& ctx_;
    Scene scene_; // without its primitives: the projection and the window
    Settings settings_;
    Filter filter_;
    Projection view_; // widened by the apron
    gl::SceneRenderer renderer_;
    std::optional<gl::Framebuffer> msaa_, resolved_;
    std::optional<gl::ShaderResolve> shader_;
    std::vector<glm::vec2> positions_;
    std::vector<glm::dvec2> offsets_;
    std::vector<WeightedSample> passes_; // the offsets as accum_jitter's weighted samples
    std::optional<gl::Accumulator> accum_;
};

// Technique(ctx, scene, s).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

} // namespace aa::multisample
