// Whether this driver's GL_POLYGON_SMOOTH gives fractional coverage, and the coverage path
// --coverage auto takes from that: plumbing of the technique (technique.cpp), kept apart so
// that the technique file holds the book's steps. Header-only: the sample's library builds
// technique.cpp alone.
#pragma once

#include "core/errors.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "polygon_smooth/technique.h"
#include "scene/builtin.h"

#include <optional>
#include <string>

namespace aa::polygon_smooth {

// GL_POLYGON_SMOOTH measured as the caps probe measures it (gl/caps.h): the built-in 'edge'
// with (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) blending in a single-sampled RGBA8 target.
inline DriverProbe probe_polygon_smooth(gl::Context& ctx) {
    const Scene edge = builtin_scene("edge");
    gl::Framebuffer fb(ctx, {.width = edge.width, .height = edge.height, .depth = false});
    gl::SceneRenderer renderer(ctx, edge, gl::Shading::PlainBlended);
    const gl::Functions& gl = ctx.gl();
    fb.bind();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_POLYGON_SMOOTH);
    gl.Hint(GL_POLYGON_SMOOTH_HINT, GL_NICEST);
    renderer.draw();
    gl.Disable(GL_POLYGON_SMOOTH);
    gl.Disable(GL_BLEND);
    ctx.check();
    const Image img = fb.read_rgba();
    DriverProbe p;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float v = img.at(x, y).r;
            p.covered += v > 0;
            p.partial += v > 0 && v < 1;
        }
    return p;
}

// Driver or Shader for Auto, by the probe (kept in `probe` for the caller to report).
inline Coverage resolve(gl::Context& ctx, Coverage asked, std::optional<DriverProbe>& probe) {
    if (asked != Coverage::Driver && asked != Coverage::Auto) return asked;
    probe = probe_polygon_smooth(ctx);
    const bool fractional = probe->partial > 0;
    if (asked == Coverage::Driver && !fractional)
        throw Unavailable("--coverage driver: GL_POLYGON_SMOOTH is accepted and ignored by this "
                          "driver (caps probe: 0 partial of " +
                          std::to_string(probe->covered) + " covered pixels)");
    return fractional ? Coverage::Driver : Coverage::Shader;
}

} // namespace aa::polygon_smooth
