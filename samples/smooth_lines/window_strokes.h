// The scene's lines and points in window space for Technique (technique.h): the segments and
// centres of the reference's window primitives (to_window: transformed and clipped to near..far
// in double), so that GL_LINES / GL_POINTS draw what the reference integrates. For the programs
// and tools that link the reference (the technique library itself does not).
#pragma once

#include "geometry/window.h"
#include "gl/brush_strokes.h"
#include "smooth_lines/technique.h"

#include <vector>

namespace aa::smooth_lines {

inline std::vector<WindowStroke> window_strokes(const Scene& scene, const geom::WindowScene& ws) {
    std::vector<WindowStroke> out;
    for (const gl::SceneStroke& ss : gl::scene_strokes(scene, ws)) // caps: not smooth lines'
        out.push_back({ss.brush.stroke, ss.source});
    return out;
}

// `threads` as to_window's (0: all cores); the result is the same for any count.
inline std::vector<WindowStroke> window_strokes(const Scene& scene, int threads = 1) {
    return window_strokes(scene, geom::to_window(scene, {0, 0}, 0, threads));
}

} // namespace aa::smooth_lines
