// The scene's lines and points in window space for Technique (technique.h): the segments and
// centres of the reference's window primitives (to_window: transformed and clipped to near..far
// in double), so that GL_LINES / GL_POINTS draw what the reference integrates. For the programs
// and tools that link the reference (the technique library itself does not).
#pragma once

#include "geometry/window.h"
#include "smooth_lines/technique.h"

#include <vector>

namespace aa::smooth_lines {

inline std::vector<WindowStroke> window_strokes(const Scene& scene, const geom::WindowScene& ws) {
    std::vector<WindowStroke> out;
    for (const geom::WindowPrimitive& w : ws.primitives) {
        const Primitive& p = scene.primitives[w.source];
        // A round cap's discs (continues) are parts of their line, not strokes.
        if (p.type == PrimitiveType::Triangle || w.continues) continue;
        gl::Stroke st;
        st.color = glm::vec4(p.color);
        st.is_line = p.type == PrimitiveType::Line;
        if (st.is_line) {
            st.size = float(p.width);
            const glm::dvec2 a = w.segment_a, b = w.segment_b;
            st.a = {a, w.depth.at(a.x, a.y)};
            st.b = {b, w.depth.at(b.x, b.y)};
        } else {
            st.size = float(p.size);
            st.a = {w.center, w.depth.c};
        }
        out.push_back({st, w.source});
    }
    return out;
}

// `threads` as to_window's (0: all cores); the result is the same for any count.
inline std::vector<WindowStroke> window_strokes(const Scene& scene, int threads = 1) {
    return window_strokes(scene, geom::to_window(scene, {0, 0}, 0, threads));
}

} // namespace aa::smooth_lines
