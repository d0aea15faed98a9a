// Draws an aa::Scene with GL exactly as the scene file defines its primitives:
//   triangles as they are; lines as the ideal rectangle of width w pixels between the projected
//   endpoints, with their caps (square: the rectangle w/2 longer at each end; round: the
//   rectangle and a disc of diameter w on each end, their union tested per sample and its
//   depth the nearest part's, as the reference's parts); points as the ideal disc of diameter
//   s pixels. Coverage shading draws every cap's exact area (gl/coverage_shader.h). Primitives are
//   drawn in file order (painter's order, no blending: a primitive replaces what lies under it),
//   with the depth test GL_LESS when scene.depth_test.
//
// Precision: scenes may sit far from the origin (1e5..1e7), where float32 vertices lose whole
// pixels, and a primitive may reach far outside the view (1e10). The renderer clips every
// primitive in double to a guard band around the scene's view volume (about three windows wide
// in each direction), then subtracts the centre of what is left from every vertex in double and
// folds that translation into the matrix in double, so only small numbers reach float32 and a
// far primitive costs the others nothing. A still primitive is clipped once. A moving one is
// clipped where it is at the time drawn: moved there in double (Primitive::at_time) and clipped
// as a still one, again at each new time, unless its translation keeps it inside the band over
// the whole shutter (then the shader adds t * translate to the file's vertices: no clip could
// cut it). Moving primitives count for the centre only when nothing still is drawn.
#pragma once

#include "scene/scene.h"

#include <glm/glm.hpp>
#include <memory>
#include <vector>

namespace aa::gl {

// draw(projection) may show the view of the scene's own projection shifted or widened by up to
// this many window pixels (jitter, overdraw's apron); anything further out may have been
// clipped away.
inline constexpr double kMaxViewShiftPx = 16.0;

class Context;
class Program;

// How draw() shades the primitives.
enum class Shading {
    Plain, // as described above: flat colour, point-sampled coverage, blending off
    // Ideal GL_*_SMOOTH: every primitive is drawn over a footprint that reaches every pixel it
    // touches, with fragment colour (rgb, a * the exact area of the pixel inside the shape)
    // (gl/coverage_shader.h). Blending is the caller's: draw() leaves it as set. Meant for
    // single-sampled targets (the coverage is per pixel).
    Coverage,
    // As Plain, but blending is the caller's (GL_POLYGON_SMOOTH and the other smooth flags:
    // the driver's coverage reaches the blend as fragment alpha).
    PlainBlended,
    // The two parts of Coverage (gl/coverage_shader.h, Part): the wholly covered interiors of
    // opaque triangles in flat colour, and the rest with exact coverage. Each primitive at the
    // depth of its rank in the draw (first drawn nearest); depth test, depth writes and
    // blending are the caller's. Drawing interiors (depth only, GL_LESS), then bands (GL_LESS),
    // then interiors again (GL_EQUAL) with SRC_ALPHA_SATURATE gives Coverage's image with the
    // expensive stage on the edges alone: for GPUs. On llvmpipe it is slower than Coverage
    // (measured 59-96 against 30-50 ms a 1024^2 frame): it shades 4x4 blocks, and the thin
    // bands touch nearly as many of them as the whole primitives do.
    CoverageInterior,
    CoverageBand
};

class SceneRenderer {
  public:
    // Uploads the vertex data once (VBOs on the current context / `ctx`).
    explicit SceneRenderer(const Scene& scene); // uses Context::current(); throws if none
    SceneRenderer(Context& ctx, const Scene& scene, Shading shading = Shading::Plain);
    ~SceneRenderer();
    SceneRenderer(const SceneRenderer&) = delete;
    SceneRenderer& operator=(const SceneRenderer&) = delete;

    // Draws every primitive into the bound framebuffer with clip = projection * modelview *
    // vertex, each vertex moved to Primitive::at_time(v, time) (translation inside the band in
    // the vertex shader; any other moving primitive is moved and clipped in double and
    // re-uploaded when the time changes). Line widths and disc sizes are
    // in pixels of the current viewport. In a multisampled target discs are evaluated per
    // sample. The depth test, depth function, blending, program and vertex array binding are
    // saved and restored; blending is off while it draws. Smooth flags are the caller's.
    void draw(const glm::dmat4& projection, double time = 0.0);
    // Convenience: the scene's own projection.
    void draw(double time = 0.0);
    // Clears colour to the scene's background and depth to 1.
    void clear(const Scene& scene);
    void clear() { clear(scene_); }

    const glm::dvec3& centre() const { return centre_; }

  private:
    struct Run {
        PrimitiveType type;
        int first, count; // in vertices
        LineCap caps = LineCap::Butt;
    };
    // A primitive moved to the draw's time and clipped there (it turns, or its translation
    // takes it across the band): its pieces at uploaded_time_ lie at [first, first + count).
    struct PerTime {
        Primitive primitive;
        int first = 0, count = 0;
    };
    // One primitive in file order (only while some are PerTime: the runs are rebuilt from
    // these at each new time). per_time < 0: fixed vertices [first, first + count).
    struct Entry {
        PrimitiveType type;
        LineCap caps;
        int first, count;
        int per_time; // index in per_time_, or -1
    };
    void build_runs();
    void upload_per_time(double time);
    Context& ctx_;
    Scene scene_; // a copy without the primitives' vertex lists (kept for clear() and depth)
    glm::dmat4 mvp_{1.0};  // the scene's projection * modelview, as clipped against
    glm::dvec3 band_{0.0}; // the guard band's half extents in clip space (x, y, z per w)
    glm::dvec3 centre_{0.0};
    std::vector<Run> runs_;
    unsigned vao_ = 0, vbo_ = 0;
    std::unique_ptr<Program> triangles_, lines_, points_;
    std::unique_ptr<Program> round_lines_; // round-capped lines' program (when there are any)
    bool per_sample_ = false;
    std::vector<PerTime> per_time_; // usually none
    std::vector<Entry> order_;      // empty when per_time_ is
    int per_time_first_ = 0;        // the first vertex after the fixed ones
    bool per_time_uploaded_ = false;
    double uploaded_time_ = 0.0; // the time per_time_ holds in the buffer
    Shading shading_ = Shading::Plain;
};

} // namespace aa::gl
