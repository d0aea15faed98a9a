// Lines and points drawn as real GL_LINES / GL_POINTS with glLineWidth / glPointSize, for the
// driver's own smoothing (GL_LINE_SMOOTH / GL_POINT_SMOOTH, book 10.4). SceneRenderer draws
// lines as rectangles and points as shader discs, which no driver smooths; this draws what the
// smoothing applies to.
//
// Input in WINDOW space (x, y in pixels of the target, z the window depth in [0, 1]), already
// transformed and clipped to near..far in double by the caller (the samples use the
// reference's to_window, so GL draws the segments the reference integrates). Segments are
// clipped here, in double, to the window grown by a guard band, so only small numbers become
// float. Blending, smoothing, hints and depth state are the caller's; the program is this
// class's own (Mesa 22.3: a program that drew smooth GL_LINES renders aliased into MSAA
// targets afterwards, gl/caps.h, so it must not be shared with MSAA drawing).
#pragma once

#include <cstddef>
#include <glm/glm.hpp>
#include <memory>
#include <span>
#include <vector>

namespace aa::gl {

class Context;
class Program;

struct Stroke {
    bool is_line = true;
    glm::dvec3 a{0.0}, b{0.0}; // a line's ends; a point is at a
    float size = 1;            // line width or point size in pixels, as glLineWidth takes it
    glm::vec4 color{1.0f};
};

// Clips segment a-b to the window w x h grown by `margin` (Liang-Barsky, in double); false when
// nothing is left.
bool clip_to_guard(glm::dvec3& a, glm::dvec3& b, double w, double h, double margin);

class SmoothStrokes {
  public:
    SmoothStrokes(Context& ctx, std::span<const Stroke> strokes, int width, int height);
    ~SmoothStrokes();
    SmoothStrokes(const SmoothStrokes&) = delete;
    SmoothStrokes& operator=(const SmoothStrokes&) = delete;

    // Every stroke, in order (runs of one kind and size share a glDrawArrays).
    void draw();
    // Stroke k alone (an index into the constructor's list). A stroke clipped away draws nothing.
    void draw_one(std::size_t k);
    std::size_t size() const { return first_.size(); }

  private:
    struct Batch {
        unsigned mode;
        float size;
        int first, count; // in vertices
    };
    void draw(const std::vector<Batch>& batches);

    Context& ctx_;
    std::unique_ptr<Program> program_;
    unsigned vao_ = 0, vbo_ = 0;
    std::vector<Batch> batches_;
    std::vector<int> first_; // first vertex of each stroke, -1 when clipped away
    std::vector<Stroke> strokes_;
};

} // namespace aa::gl
