// What a driver really does for antialiasing, measured by drawing rather than believed from
// glGet: drivers accept GL_POLYGON_SMOOTH and ignore it, round points without soft edges, and
// hand out multisample FBOs that can silently render aliased.
//
// The probe restores every piece of state it changes (enables, blend function, hints, widths,
// clear colour, framebuffer bindings, viewport), because leftover smooth or multisample state is
// exactly what makes later MSAA renders in the same context come out aliased. It does overwrite
// the default framebuffer's colour and the accumulation buffer's contents.
#pragma once

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace aa::gl {

class Context;

struct SampleCountCaps {
    int requested = 0;
    int actual = 0;                   // GL_RENDERBUFFER_SAMPLES (0 = single-sampled)
    std::vector<glm::vec2> positions; // glGetMultisamplefv, pixel-relative, y up
};

// A white slanted primitive drawn on black: how many pixels came out strictly between 0 and 1.
struct CoverageProbe {
    bool enable_accepted = false; // glEnable raised no error
    int covered_pixels = 0;       // value > 0
    int partial_pixels = 0;       // 0 < value < 1 (8-bit: 1..254)
    bool fractional() const { return partial_pixels > 0; }
};

// Which edges own the samples lying exactly on them, in GL window coordinates (y up).
// Measured on axis-aligned edges through pixel centres; any of the four combinations can come
// out (Mesa 22.3: llvmpipe bottom-left everywhere; softpipe bottom-right in FBOs and EGL's
// window, top-right in OSMesa's, whose rows it stores top-down).
struct FillRule {
    bool bottom_edge_inside = false; // a horizontal edge with the interior above it
    bool top_edge_inside = false;
    bool left_edge_inside = false; // a vertical edge with the interior to its right
    bool right_edge_inside = false;
    // Drawn in an FBO although the default framebuffer was asked for: the window was smaller
    // than the probe's 3 x 3 pixels.
    bool fell_back_to_fbo = false;
    // Exactly one of top/bottom and one of left/right own: a rule the emulation can model.
    bool consistent() const {
        return bottom_edge_inside != top_edge_inside && left_edge_inside != right_edge_inside;
    }
    std::string name() const; // "bottom-left", "top-left", ... or "inconsistent"
};

struct Caps {
    std::string backend, device, renderer, version, vendor, glsl_version;
    std::string device_notes;          // why the EGL auto choice passed over other devices
    std::string cpu_vendor, cpu_model; // llvmpipe output can differ by 1 LSB between CPUs
    bool debug_output = false;
    // subpixel_bits: GL_SUBPIXEL_BITS as glGet reports it. snap_bits_*: the vertex snapping
    // measured by drawing (probe_snap_bits), which is what the emulation uses: softpipe
    // reports 4 but rasterizes unsnapped floats.
    int max_samples = 0, subpixel_bits = 0, max_renderbuffer_size = 0, max_texture_size = 0;
    int snap_bits_fbo = -1, snap_bits_default = -1;
    std::vector<SampleCountCaps> sample_counts; // every request 1..max that an FBO accepted
    bool multisample_enabled = false;           // GL_MULTISAMPLE at probe time

    struct Accum {
        bool present = false;
        int red_bits = 0, green_bits = 0, blue_bits = 0, alpha_bits = 0;
        std::string error;    // what glAccum raised ("" when it worked)
        bool works = false;   // GL_LOAD/GL_RETURN of a grey came back within 1/255
        std::string overflow; // "wraps", "saturates" or "other": 0.75 + 0.75 returned as?
    } accum;

    CoverageProbe polygon_smooth, line_smooth, point_smooth;
    CoverageProbe msaa;              // max samples, no smooth flags, resolved (probed first)
    CoverageProbe msaa_after_smooth; // the same again after the smooth probes (fresh program)
    // Driver bug seen on Mesa 22.3 llvmpipe: a program that drew GL_LINES with GL_LINE_SMOOTH
    // renders aliased into multisampled targets afterwards (flag disabled again or not), until
    // it draws once into a single-sampled target. Other programs are unaffected.
    bool msaa_dies_after_smooth_line = false;
    FillRule fill_rule_fbo;      // single-sampled FBO, vertices on pixel centres
    FillRule fill_rule_default;  // the context's default framebuffer
    bool state_restored = false; // every enable touched reads back as before
};

Caps probe_caps(Context& ctx);
// Where the passes a fill rule is measured for are drawn: the rule may differ between them.
enum class DrawTarget { DefaultFramebuffer, Fbo };
// The rule, from triangles with vertices on pixel centres drawn into `target` (the default
// framebuffer at most 32 x 32 pixels of it, an FBO when the window has under 3 x 3).
FillRule probe_fill_rule(Context& ctx, DrawTarget target);

// Vertex snapping measured by drawing, as b in "window positions round to the nearest 1/2^b
// pixel": a vertical edge of the side that owns ties (`rule`, measured in the same target) is
// drawn 0.75 / 2^k pixels off a pixel centre, k = 1..kMaxSnapProbeBits; it covers that centre
// exactly when snapping moves it onto the centre, i.e. for k >= b + 1. Returns 0 when no k
// snapped (no snapping finer than 2^-16 px: a float rasterizer), -1 when the rule is
// inconsistent or the coverage is not the monotonic pattern snapping gives (no model). Assumes
// round to nearest, as the emulation does (a truncating driver would measure b - 1); x only.
inline constexpr int kMaxSnapProbeBits = 16;
int probe_snap_bits(Context& ctx, DrawTarget target, const FillRule& rule);

nlohmann::json to_json(const Caps& caps);
std::string to_text(const Caps& caps); // human-readable, one fact per line

// From /proc/cpuinfo ("GenuineIntel", "AuthenticAMD", ...); "unknown" when unreadable.
std::string cpu_vendor();
std::string cpu_model();

} // namespace aa::gl
