// smooth_lines: antialiased lines and points by coverage as alpha (book 10.4).
//
// The opaque triangles are drawn first. Then every line with GL_LINE_SMOOTH and every point
// with GL_POINT_SMOOTH, as real GL_LINES / GL_POINTS of glLineWidth / glPointSize: the driver
// turns each fragment's coverage into alpha, and blending puts it onto what is there,
// GL_SRC_ALPHA with GL_ONE_MINUS_SRC_ALPHA (`over`, the area model) or GL_ONE (`add`, the
// stroke display's model). Depth test on and depth mask off, so that opaque geometry hides the
// lines but the lines never hide one another (depth_mask = true is the book's wrong way).
// Where the driver's smoothing is off or ignored, the exact-coverage shader
// (gl/coverage_shader.h) computes each fragment's alpha instead, under the same blend state.
#pragma once

#include "gl/caps.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h" // GLenum
#include "gl/scene_renderer.h"
#include "gl/smooth_strokes.h"
#include "image/image.h"
#include "scene/scene.h"

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace aa::smooth_lines {

struct Settings {
    // GL_LINE_SMOOTH_HINT and GL_POINT_SMOOTH_HINT: fastest | nicest | dont_care.
    std::string hint = "nicest";
    std::string blend = "over";    // over: GL_ONE_MINUS_SRC_ALPHA; add: GL_ONE (destination factor)
    bool reverse = false;          // the lines and points in reverse order
    bool depth_mask = false;       // depth writes while drawing them (the book: off)
    std::string coverage = "auto"; // driver (GL's smoothing) | shader (exact coverage) | auto
    // An GL_SRGB8_ALPHA8 target with GL_FRAMEBUFFER_SRGB: blending in linear space, stored
    // sRGB-encoded (smooth_lines_study --srgb).
    bool srgb = false;
};

// Settings::hint as the GL enum (GL_FASTEST, GL_NICEST, GL_DONT_CARE).
GLenum smooth_hint(const std::string& hint);

// A line or point of the scene as GL_LINES / GL_POINTS take it: in window space, transformed
// and clipped to near..far in double by the caller, so that GL draws the segments the
// reference integrates (window_strokes.h makes them with the reference's to_window; a
// clipped-away primitive is absent). Sizes as the scene gives them; `source` indexes
// Scene::primitives.
struct WindowStroke {
    gl::Stroke stroke;
    std::size_t source = 0;
};

// The sizes the driver smooths (GL_SMOOTH_LINE_WIDTH_RANGE, GL_SMOOTH_POINT_SIZE_RANGE).
// Sizes outside are CLAMPED into the range, as GL itself does with a width it cannot draw:
// refusing them would refuse the default scene on llvmpipe, whose smooth lines start at 1 px.
struct SmoothRanges {
    float lines[2] = {0, 0}, points[2] = {0, 0};
    int clamped = 0;
    std::string first; // the first size clamped, for the program's warning
};

class Technique {
  public:
    // Set-up: probes the driver's smoothing, resolves `coverage`, uploads the triangles and the
    // strokes, makes the RGBA8 + depth target of the scene's size.
    Technique(gl::Context& ctx, const Scene& scene, const Settings& settings,
              std::span<const WindowStroke> strokes);
    ~Technique();
    Technique(const Technique&) = delete;
    Technique& operator=(const Technique&) = delete;

    // One frame: the opaque triangles, then the smooth lines and points blended; read back.
    Image frame();

    bool uses_shader() const { return use_shader_; } // the coverage path taken
    const gl::Caps& caps() const { return caps_; }
    const SmoothRanges& ranges() const { return ranges_; }
    // Why the driver path cannot be judged on this scene ("" when it can): caps GL_LINES do not
    // draw, smoothing the caps probe measured as hard-edged, sizes clamped.
    const std::string& driver_blocker() const { return driver_blocker_; }

    // The parts of frame(), for the study's variants and per-primitive sums. Each stroke in
    // draw order: its scene index, and the size GL draws it with (clamped on the driver path).
    const std::vector<std::size_t>& stroke_sources() const { return sources_; }
    double drawn_size(std::size_t k) const;
    gl::Framebuffer& target() { return *target_; }
    gl::SceneRenderer& opaque() { return *opaque_; }
    void draw_strokes(); // every stroke, no state set
    // Stroke k alone as the driver draws it, no state set (the shader path's is
    // stroke_scene(scene, {stroke_sources()[k]}) drawn with coverage shading).
    void draw_stroke(std::size_t k);
    const Settings& settings() const { return settings_; }

  private:
    gl::Context& ctx_;
    Scene scene_;
    Settings settings_;
    gl::Caps caps_;
    SmoothRanges ranges_;
    std::string driver_blocker_;
    bool use_shader_ = false;
    std::vector<std::size_t> sources_;
    std::vector<gl::Stroke> strokes_; // the driver path's, sizes clamped
    std::unique_ptr<gl::SceneRenderer> opaque_, shaded_;
    std::unique_ptr<gl::SmoothStrokes> driver_;
    std::unique_ptr<gl::Framebuffer> target_;
    unsigned srgb_texture_ = 0;
};

// Technique(ctx, scene, settings, strokes).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& settings,
             std::span<const WindowStroke> strokes);

// The scene's primitives `sources`, in that order, with the depth test on (GL_LESS, as the
// driver path has it): what the shader path draws with coverage shading.
Scene stroke_scene(const Scene& scene, std::span<const std::size_t> sources);

} // namespace aa::smooth_lines
