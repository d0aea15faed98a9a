// polygon_smooth — polygon antialiasing with GL_SRC_ALPHA_SATURATE (book section 10.6), as a
// library.
//
// One pass. Each polygon's fragment carries its coverage of the pixel as alpha; the target
// keeps destination alpha (an RGBA8 FBO), cleared to 0. With the polygons drawn FRONT TO BACK
// and the blend (GL_SRC_ALPHA_SATURATE, GL_ONE), a fragment adds f * colour with
// f = min(coverage, 1 - destination alpha), and destination alpha grows by the coverage: each
// polygon gets the share of the pixel the ones in front of it left. The background is drawn
// last, a window-filling polygon of alpha 1 that takes what is left. Depth test off.
//
// Where the coverage comes from (Settings::coverage):
//   Driver  GL_POLYGON_SMOOTH with GL_NICEST, as the book has it (Unavailable when the probe
//           measures no fractional pixel: llvmpipe accepts the flag and ignores it);
//   Msaa    the fraction of the pixel's N samples the polygon covers, as alpha (mask_coverage.h);
//   Shader  the exact area of the pixel inside the polygon (gl/coverage_shader.h) over a
//           conservatively enlarged footprint;
//   Auto    Driver where the probe measures fractional coverage, else Shader.
// Outlined is the book's other variant: aliased polygons outlined with antialiased lines.
//
// The sort is the application's part of the visibility (the book: "sorting the polygons from
// front to back in eye space and submitting them in that order"): sort_primitives() takes the
// primitives to window space and orders them by their depth planes and overlaps with the
// geometry module (geometry/window.h, geometry/depth_order.h, GL-free and shared with the
// reference, which integrates the same window primitives), and the technique submits the
// polygons in that order.
#pragma once

#include "geometry/depth_order.h"
#include "geometry/window.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/scene_renderer.h"
#include "gl/shader.h"
#include "image/image.h"
#include "scene/scene.h"

#include <cstddef>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <vector>

namespace aa::polygon_smooth {

class MaskCoverage; // mask_coverage.h

enum class Blend {
    Saturate, // (SRC_ALPHA_SATURATE, ONE) front to back: the book's
    Over      // (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) back to front: the seams it leaks, for study
};
enum class Coverage { Driver, Msaa, Shader, Auto };

struct Settings {
    Blend blend = Blend::Saturate;
    Coverage coverage = Coverage::Auto;
    bool sorted = true; // false: the file's order (what the sort is for, shown by leaving it out)
};

// Coverage::Msaa asks for this many samples (the driver may grant fewer: llvmpipe 4).
inline constexpr int kMaskSamples = 8;

// A primitive as it lands in the window (pixels, y up): what the msaa path draws.
struct WindowShape {
    std::vector<glm::dvec2> polygon; // convex, counter-clockwise (unused for a disc)
    bool disc = false;
    glm::dvec2 centre{0.0};
    double radius = 0.0;
    glm::dvec4 color{1.0};
};

// The order the polygons are submitted in: front to back for Saturate, back to front for
// Over, or the file's order (Settings::sorted false).
struct DrawOrder {
    const char* name = "file";           // "front-to-back", "back-to-front" or "file"
    std::vector<std::size_t> primitives; // indices into Scene::primitives, first drawn first
    geom::WindowScene window;            // the same primitives in window space, in that order,
                                         // depth test off (the order does the hiding)
    geom::DepthOrder depth;              // what the sort found (pairs; none when unsorted)
};

// The sort, GL-free: the scene's primitives in window space (geom::to_window) ordered by
// geom::front_to_back_order (Over: reversed), or left in the file's order. Unavailable for a
// round-capped line (a union of window parts, which this blend would count twice where they
// overlap); BadInput for a cyclic overlap (no front-to-back order exists).
DrawOrder sort_primitives(const Scene& scene, const Settings& s);

// GL_POLYGON_SMOOTH measured on a slanted white triangle (the built-in 'edge') over black:
// pixels with value > 0, and of those the ones strictly between 0 and 1.
struct DriverProbe {
    int covered = 0, partial = 0;
};

// Set up once (the sort, the probe, the RGBA8 target with destination alpha, the polygons
// uploaded in the order), then frame() as often as wanted. The context must stay current and
// outlive the technique. Unavailable: Driver coverage the driver ignores, no destination alpha,
// Msaa with under 2 samples, and sort_primitives' refusals.
class Technique {
  public:
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s); // sorts it itself
    // With the order sort_primitives(scene, s) gave (a program that sorts first, to refuse a
    // scene it cannot sort before any GL work).
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s, DrawOrder order);
    ~Technique();
    Image frame(); // one frame, read back as float RGBA

    const DrawOrder& order() const { return order_; }                         // as drawn
    Coverage coverage_used() const { return coverage_used_; }                 // Auto resolved
    const std::optional<DriverProbe>& driver_probe() const { return probe_; } // Driver, Auto
    int msaa_samples() const; // the samples the msaa path got (0 unless Msaa)

  private:
    gl::Context& ctx_;
    DrawOrder order_;
    Blend blend_;
    glm::vec4 background_color_;
    std::optional<DriverProbe> probe_;
    Coverage coverage_used_;
    std::unique_ptr<MaskCoverage> mask_; // Msaa only
    gl::Framebuffer target_;
    gl::SceneRenderer polygons_; // in the draw order
    gl::FullscreenPass pass_;
    gl::Program background_;
};

// Technique(ctx, scene, s).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

// The variant: the polygons drawn aliased in the file's order (with the scene's own depth
// test), then every triangle's edges drawn over them as 1-pixel antialiased lines (exact
// coverage, OVER blending, in the file's order, no depth test), and the scene's lines and points
// drawn antialiased the same way. No destination alpha, no sort.
class Outlined {
  public:
    Outlined(gl::Context& ctx, const Scene& scene);
    Image frame();

  private:
    gl::Context& ctx_;
    gl::Framebuffer target_;
    gl::SceneRenderer fill_, outlines_;
};

} // namespace aa::polygon_smooth
