// Exact pixel coverage in GLSL: the area of the pixel square inside a primitive, computed per
// fragment from the primitive's window-space shape, over a footprint enlarged so that every
// pixel the primitive touches gets a fragment. The shader side of "ideal GL_*_SMOOTH":
// polygon_smooth (triangles), smooth_lines (the rectangles of wide lines) and texture_brush
// (the discs of points) share it.
//
// The shapes (as the reference's WindowPrimitive, reference/reference.h):
//   triangles -> the triangle clipped to near..far (up to 5 vertices), in window space
//   lines     -> the segment clipped to near..far, as the width-wide rectangle (butt caps), or
//                that rectangle lengthened by half the width at each end (square caps, the
//                uniform `float u_line_reach` = 1; 0 or unset: butt). Round caps: drawn as
//                square caps (the footprint then holds the end discs), with
//                round_capped_line_fragment_shader(), which takes the butt rectangle and the
//                half-disc beyond each end back from that longer rectangle. Depth: the
//                rectangle's plane continued over the caps (the reference's end discs have
//                the end's constant depth: they differ only where a cap meets other depths).
//   points    -> the disc of diameter `size` round the projected centre (culled outside
//                near..far)
//
// The area (functions_glsl):
//   Polygons, by Green's theorem: area(P inside the unit square S) = sum over the edges of P of
//   the integral of clamp(x, 0, 1) dy along the edge, y restricted to [0, 1] (positive for a
//   counter-clockwise polygon). Each edge's integral is split where x crosses 0 and 1 into at
//   most three pieces on which the integrand is linear (midpoint rule: exact). No clipping
//   loops, any vertex count, and the term of an edge is bit-for-bit the negative of the term
//   of the same edge walked the other way: polygons sharing an edge (a mesh) sum to exactly
//   the coverage of their union up to the rounding of the sums.
//   Discs, in closed form: the cross-section at height y is [cx - h, cx + h], h = sqrt(r^2 -
//   (y - cy)^2); its clamped length is integrated over the pieces between the heights where
//   cx +- h crosses 0 or 1, using the antiderivative of sqrt(r^2 - u^2).
//   Everything is in pixel-local coordinates (window position minus the pixel's lower-left
//   corner), so float rounding is relative to the window size: about 1e-3 px of vertex
//   position at 16384 pixels, 6e-5 px at 1024. Measured against the reference
//   (tests/test_gl_coverage.cpp, llvmpipe): max area error per pixel 4.8e-5 (polygons) and
//   6.4e-5 (discs) in a 1024-pixel window, 1.1e-3 and 1.7e-3 out to x = 16384.
//
// The footprint (geometry_shader): the Minkowski sum of the shape with the square of half-side
// kFootprintHalfSide (0.5 plus a margin for float rounding): a pixel square meets the shape
// exactly when the pixel's centre lies in that sum, so the rasteriser's own point sampling at
// pixel centres gives every touched pixel a fragment. For a convex n-gon the sum is the n-gon
// with a square corner added at each vertex (at most n + 4 vertices), emitted as one strip.
// Fragments of pixels the shape does not really reach get coverage 0.
//
// Interface of the three stages (all GLSL 3.30):
//   vertex stage (the caller's, e.g. SceneRenderer's): gl_Position in clip space,
//     `out vec4 v_color;` and `out float v_param;` (line width / point diameter in pixels;
//     unused for triangles).
//   geometry stage (geometry_shader(shape)): uniforms `vec2 u_viewport` (size in pixels) and
//     `vec2 u_viewport_origin` (its lower-left corner in window coordinates; 0 when unset);
//     writes gl_Position (NDC, w = 1, z on the shape's depth plane, clamped to near..far at
//     the footprint's vertices so GL never clips the footprint) and the flat outputs below.
//   fragment stage: functions_glsl() declares the inputs
//       flat in vec4 f_color;                                 // the primitive's colour
//       flat in int  f_count;                                 // polygon vertex count, 0: disc
//       flat in vec2 f_vertex[AA_COVERAGE_MAX_VERTICES];     // window space, counter-clockwise;
//                                                             // from f_count on: f_vertex[0]
//       flat in vec3 f_disc;                                  // centre.xy, radius (window px)
//     and the functions
//       float aa_polygon_area(vec2 pixel, vec2 v[AA_COVERAGE_MAX_VERTICES], int n);
//       float aa_disc_area(vec2 pixel, vec2 centre, float radius);
//       float aa_fragment_coverage();   // of this fragment's pixel, from the inputs above
//     where `pixel` is the pixel's lower-left corner in window coordinates
//     (floor(gl_FragCoord.xy)) and the result is in [0, 1]. fragment_shader() is the complete
//     stage of ideal smoothing: colour (rgb, a * coverage), discarded where coverage is 0.
// A caller wanting other outputs (texture coordinates) writes its own fragment stage on
// functions_glsl(); GLSL sources are built from these strings by plain concatenation after a
// `#version 330` line (kVersion).
#pragma once

#include <string>

namespace aa::gl::coverage {

// Vertices a polygon can have after the geometry stage: a triangle clipped by the near and the
// far plane has 5, a wide line's rectangle 4. The GLSL constant AA_COVERAGE_MAX_VERTICES.
inline constexpr int kMaxVertices = 5;
// Half-side of the square the footprint is enlarged by: half a pixel, plus 1/64 px for the
// float rounding of window positions (under 1e-3 px below 16384 px).
inline constexpr double kFootprintHalfSide = 0.5 + 1.0 / 64.0;

enum class Shape { Triangles, Lines, Points };

// The footprint in two parts, so that the expensive fragment stage runs only along the edges:
//   Interior: the triangle shrunk so that every pixel whose centre it contains lies wholly
//     inside the triangle (coverage 1): drawn with interior_fragment_shader(), flat colour.
//     Only opaque triangles (colour alpha 1) have one; lines, points and clipped polygons don't.
//   Band: the footprint minus the interior (all of it where there is no interior), drawn with
//     fragment_shader().
// The pixel centres of interior and band partition the footprint's (shared vertices, the same
// float arithmetic, the rasteriser's fill rule). Both put every primitive at the depth of its
// rank in the draw, (u_rank_base + gl_PrimitiveIDIn + 1) / (u_rank_total + 2) in window depth
// (uniforms int u_rank_base, u_rank_total: the caller's count of the primitives drawn before
// this draw call, and of all), so that a depth buffer can keep the draw order across passes.
enum class Part { Whole, Interior, Band };
const std::string& geometry_shader(Shape shape, Part part);
const std::string& interior_fragment_shader();

// "#version 330\n"
const char* version();

// GLSL (no #version): bool aa_clip_near_far(inout vec4 p0, inout vec4 p1) clips the clip-space
// segment p0-p1 to the near and far planes (w + z >= 0, w - z >= 0) and returns false when
// nothing is left: the line geometry stages' first step (the reference's to_window does the
// same in double).
const char* clip_near_far_glsl();

// The fragment-side GLSL (no #version): AA_COVERAGE_MAX_VERTICES, the flat inputs, and the
// functions listed above.
const std::string& functions_glsl();

// The geometry stage for one input primitive type, complete with #version.
const std::string& geometry_shader(Shape shape);

// The complete fragment stage of ideal smoothing: frag_color = (rgb, a * coverage).
const std::string& fragment_shader();
// The same for one input type's geometry stage only (faster: no loop, no other shape's code;
// llvmpipe runs every branch). The GLSL function behind it is aa_shape_coverage(int shape).
const std::string& fragment_shader(Shape shape);
// The fragment stage for round-capped lines drawn by geometry_shader(Shape::Lines, part) with
// u_line_reach = 1: the exact area of the capsule (the butt rectangle plus a half-disc of
// radius width/2 beyond each end) in the pixel, the half-discs as the disc's wedges over the
// pixel clipped to their half-plane (GLSL aa_round_capped_line_area).
const std::string& round_capped_line_fragment_shader();

} // namespace aa::gl::coverage
