// smooth_lines_study: the deeper measurements of smooth_lines (book 10.4) on the same technique
// (technique.h) and judgement (program.h), with every flag of smooth_lines and:
//   --line-sums      each line and point drawn alone: its summed alpha against its exact area
//   --srgb           an sRGB framebuffer (GL_FRAMEBUFFER_SRGB): blending in linear space
//   --display-gamma  the files show what a 2.2 display with this gamma correction shows
//   --color-index    colour-index antialiasing, emulated: a 16-entry ramp, no blending
//   --ref-model      which model --ref-out and --diff-out show (area, beam, exact)
// Its --json line is smooth_lines' with "gamma" (roping, moire and wash-out per display gamma),
// "lines_over_background_rmse" / "lines_over_triangles_rmse" (the colour-index comparison) and,
// with --line-sums, "per_primitive".
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "smooth_lines/program.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

using namespace aa;
using namespace aa::smooth_lines;

namespace {

// A CRT's intensity is about v^2.2 of the value it is sent; a gamma correction G sends
// v^(1/G), so the display shows v^(2.2/G): G = 2.2 shows the framebuffer linearly (coverage
// blended linearly looks right), smaller G darkens partial coverage (roping, moire), larger
// G brightens it (washed out).
constexpr double kCrtGamma = 2.2;
const double kDisplayGammas[] = {1.0, 1.6, 2.2, 2.8};

double srgb_encode(double v) {
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
double srgb_decode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// The mean of R, G, B of every pixel after f: the displayed intensity, one value a pixel.
template <class F> std::vector<double> intensity(const Image& im, F f) {
    std::vector<double> out(std::size_t(im.width) * im.height);
    for (int j = 0; j < im.height; ++j)
        for (int i = 0; i < im.width; ++i) {
            const glm::vec4 c = im.at(i, j);
            out[std::size_t(j) * im.width + i] = (f(c.r) + f(c.g) + f(c.b)) / 3;
        }
    return out;
}

struct DisplayMeasures {
    double roping_mean = 0, roping_max = 0; // relative spread of the cross-section sums
    int roping_lines = 0;                   // the isolated lines it was measured on
    double moire = 0;                       // RMS of the 8x8-block means of the displayed error
    double edge_bias = 0;                   // mean displayed error on edge pixels (> 0: washed out)
};

// Roping: for each line alone in its box (no other primitive's footprint there), the sum of
// the displayed intensity above the background across the line, column by column (row by row
// for steep lines), over the columns that cross the whole cross-section away from the ends,
// normalised by the line colour's intensity; roping = (max - min) / mean of those sums. A
// linear display of exact area coverage gives 0 (every column holds width / cos(angle)).
// Moire: the displayed error (display minus the ideal intensity, the composite read
// linearly) averaged over 8 x 8 blocks, RMS over the blocks: the eye integrates pixel-scale
// error, and a block mean keeps the low-frequency beat patterns of many close lines while
// shrinking uncorrelated per-pixel error eightfold.
DisplayMeasures display_measures(const std::vector<double>& shown, const std::vector<double>& ideal,
                                 const Scene& scene, const ref::WindowScene& ws,
                                 const std::vector<ref::Footprint>& prints,
                                 const ref::CompositeResult& area, double shown_bg,
                                 const std::function<double(double)>& show) {
    DisplayMeasures m;
    const int W = scene.width, H = scene.height;
    for (const ref::Footprint& f : prints) {
        const Primitive& p = scene.primitives[f.source];
        if (p.type != PrimitiveType::Line || f.w == 0) continue;
        bool alone = true;
        for (int y = f.y0; y < f.y0 + f.h && alone; ++y)
            for (int x = f.x0; x < f.x0 + f.w && alone; ++x)
                alone = !area.overlap_mask[std::size_t(y) * W + x];
        const ref::WindowPrimitive* w = nullptr;
        for (const auto& c : ws.primitives)
            if (c.source == f.source && !c.continues) w = &c;
        if (!alone || !w) continue;
        const glm::dvec2 a = w->segment_a, b = w->segment_b;
        const bool columns = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
        const double lo = columns ? std::min(a.x, b.x) : std::min(a.y, b.y);
        const double hi = columns ? std::max(a.x, b.x) : std::max(a.y, b.y);
        const double reach = p.width + 2; // the ends' footprint, and a pixel more
        const double full = (show(p.color.r) + show(p.color.g) + show(p.color.b)) / 3 - shown_bg;
        if (!(std::abs(full) > 1e-6)) continue;
        std::vector<double> sums;
        for (int k = int(std::ceil(lo + reach)); k + 1 <= int(std::floor(hi - reach)); ++k) {
            double sum = 0;
            const int n = columns ? f.h : f.w;
            for (int t = 0; t < n; ++t) {
                const int x = columns ? k : f.x0 + t, y = columns ? f.y0 + t : k;
                if (x < 0 || y < 0 || x >= W || y >= H) continue;
                sum += shown[std::size_t(y) * W + x] - shown_bg;
            }
            sums.push_back(sum / full);
        }
        if (sums.size() < 8) continue;
        double mean = 0;
        for (double v : sums)
            mean += v;
        mean /= double(sums.size());
        const auto [mn, mx] = std::minmax_element(sums.begin(), sums.end());
        const double r = (*mx - *mn) / mean;
        m.roping_mean += r;
        m.roping_max = std::max(m.roping_max, r);
        ++m.roping_lines;
    }
    if (m.roping_lines) m.roping_mean /= m.roping_lines;
    double sq = 0;
    int blocks = 0;
    for (int by = 0; by + 8 <= H; by += 8)
        for (int bx = 0; bx + 8 <= W; bx += 8) {
            double e = 0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x)
                    e += shown[std::size_t(y) * W + x] - ideal[std::size_t(y) * W + x];
            sq += (e / 64) * (e / 64);
            ++blocks;
        }
    m.moire = blocks ? std::sqrt(sq / blocks) : 0.0;
    double bias = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < shown.size(); ++k)
        if (area.edge_mask[k]) bias += shown[k] - ideal[k], ++n;
    m.edge_bias = n ? bias / double(n) : 0.0;
    return m;
}

nlohmann::json to_json(const DisplayMeasures& m) {
    return {{"roping_mean", m.roping_mean},
            {"roping_max", m.roping_max},
            {"roping_lines", m.roping_lines},
            {"moire", m.moire},
            {"edge_bias", m.edge_bias}};
}

// --color-index (book 10.4, emulated: Mesa has no colour-index visuals). In index mode there is
// no blending: a fragment's index has its low 4 bits replaced by its coverage, and the colour
// map holds, for each line colour, a 16-entry ramp from the background colour to it. So the
// last fragment decides the pixel, and its colour is background + (line - background) x
// round(15 coverage) / 15, whatever lay underneath. Emulated: the triangles are drawn and read
// back; then, colour cleared to 0 (depth kept), the lines with blending off store (line colour,
// coverage); the ramp is applied on the CPU where a line fragment was written (a non-zero
// colour: line colours must not be black).
Image index_frame(gl::Context& ctx, Technique& t, const Scene& scene) {
    const gl::Functions& gl = ctx.gl();
    t.target().bind();
    t.opaque().clear(scene);
    t.opaque().draw();
    const Image base = t.target().read_rgba();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(t.settings().depth_mask ? GL_TRUE : GL_FALSE);
    if (!t.uses_shader()) {
        gl.Enable(GL_LINE_SMOOTH);
        gl.Enable(GL_POINT_SMOOTH);
    }
    t.draw_strokes();
    gl.Disable(GL_LINE_SMOOTH);
    gl.Disable(GL_POINT_SMOOTH);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_DEPTH_TEST);
    ctx.check();
    const Image strokes_only = t.target().read_rgba();
    Image im = base;
    const glm::vec3 bg(scene.background);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const glm::vec4 l = strokes_only.at(x, y);
            if (glm::vec3(l) == glm::vec3(0.0f)) continue; // no line fragment here
            const float index = std::round(15.0f * l.a);   // the low 4 bits
            im.set(x, y, glm::vec4(bg + (glm::vec3(l) - bg) * (index / 15.0f), 1.0f));
        }
    return im;
}

// Gamma: roping, moire and wash-out of what a display shows, per display gamma (or, for
// --srgb, the display decoding the sRGB values), against the ideal intensities (the composite,
// read linearly).
nlohmann::json gamma_measures(const Run& r, bool srgb, const std::vector<ref::Footprint>& prints) {
    const std::vector<double> ideal = intensity(r.area.image, [](double v) { return v; });
    nlohmann::json g = nlohmann::json::object();
    auto measure = [&](const std::string& key, const std::function<double(double)>& f) {
        const glm::dvec4 bg = r.scene.background;
        const double shown_bg = (f(bg.r) + f(bg.g) + f(bg.b)) / 3;
        g[key] = to_json(display_measures(intensity(r.out.image, f), ideal, r.scene, r.ws, prints,
                                          r.area, shown_bg, f));
    };
    if (srgb) {
        measure("srgb", [](double v) { return srgb_decode(v); });
    } else {
        for (double G : kDisplayGammas) {
            char key[16];
            std::snprintf(key, sizeof key, "%.1f", G);
            measure(key, [G](double v) { return std::pow(v, kCrtGamma / G); });
        }
    }
    return g;
}

// Colour index against the RGBA model: on line pixels over the background (where it works,
// the book says) and over the triangles (where it does not).
void color_index_measures(Run& r, const std::vector<ref::Footprint>& prints) {
    std::vector<std::uint8_t> over_bg(r.area.edge_mask.size(), 0), over_poly = over_bg;
    for (const ref::Footprint& f : prints)
        for (int y = f.y0; y < f.y0 + f.h; ++y)
            for (int x = f.x0; x < f.x0 + f.w; ++x) {
                if (!(f.at(x, y) > 0)) continue;
                const std::size_t k = std::size_t(y) * r.scene.width + x;
                // The base is stored in 8 bits: within 0.6/255 of the background.
                const glm::dvec4 d = glm::dvec4(r.base.at(x, y)) - glm::dvec4(r.scene.background);
                const bool on_bg = glm::all(glm::lessThan(glm::abs(d), glm::dvec4(0.6 / 255)));
                (on_bg ? over_bg : over_poly)[k] = 1;
            }
    r.j["lines_over_background_rmse"] =
        masked_rmse(rgb_only(r.out.image), rgb_only(r.out.reference), over_bg);
    r.j["lines_over_triangles_rmse"] =
        masked_rmse(rgb_only(r.out.image), rgb_only(r.out.reference), over_poly);
}

// Per primitive: drawn alone onto transparent black with the alpha channel taking the
// fragment's alpha (GL_ONE, GL_ZERO): the summed alpha over the colour's alpha is its summed
// coverage, against the exact area of its footprint.
nlohmann::json line_sums(Run& r, const std::vector<ref::Footprint>& prints) {
    Technique& t = *r.technique;
    const gl::Functions& gl = r.ctx->gl();
    nlohmann::json per = nlohmann::json::array();
    const std::vector<std::size_t>& sources = t.stroke_sources();
    for (std::size_t k = 0; k < sources.size(); ++k) {
        t.target().bind();
        gl.ClearColor(0, 0, 0, 0);
        gl.ClearDepth(1);
        gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        std::optional<gl::SceneRenderer> one;
        if (t.uses_shader()) {
            one.emplace(*r.ctx, stroke_scene(r.scene, std::span(&sources[k], 1)),
                        gl::Shading::Coverage);
        } else {
            gl.Enable(GL_LINE_SMOOTH);
            gl.Enable(GL_POINT_SMOOTH);
        }
        gl.Hint(GL_LINE_SMOOTH_HINT, smooth_hint(t.settings().hint));
        gl.Hint(GL_POINT_SMOOTH_HINT, smooth_hint(t.settings().hint));
        gl.Enable(GL_BLEND);
        gl.BlendFuncSeparate(GL_SRC_ALPHA,
                             t.settings().blend == "add" ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA, GL_ONE,
                             GL_ZERO);
        gl.Enable(GL_DEPTH_TEST);
        gl.DepthFunc(GL_LESS);
        gl.DepthMask(t.settings().depth_mask ? GL_TRUE : GL_FALSE);
        one ? one->draw() : t.draw_stroke(k);
        gl.DepthMask(GL_TRUE);
        gl.Disable(GL_DEPTH_TEST);
        gl.Disable(GL_BLEND);
        gl.Disable(GL_POINT_SMOOTH);
        gl.Disable(GL_LINE_SMOOTH);
        r.ctx->check();
        const Image im = t.target().read_rgba();
        const Primitive& p = r.scene.primitives[sources[k]];
        double gl_sum = 0;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                gl_sum += im.at(x, y).a;
        gl_sum /= p.color.a;
        double ideal = 0;
        for (const ref::Footprint& f : prints)
            if (f.source == sources[k]) ideal = f.sum();
        const bool is_line = p.type == PrimitiveType::Line;
        per.push_back({{"index", sources[k]},
                       {"type", is_line ? "line" : "point"},
                       {"size", is_line ? p.width : p.size},
                       {"drawn_size", t.drawn_size(k)},
                       {"gl_coverage", gl_sum},
                       {"ideal_area", ideal}});
    }
    return per;
}

// Everything built anew on each call: `--batch` runs it many times in one process.
int program(int argc, char** argv) {
    SampleApp app("smooth_lines_study",
                  "smooth_lines' measurements: per-primitive coverage sums, display gamma "
                  "(roping, moire, wash-out), sRGB framebuffer, colour index (book 10.4)");
    Flags flags;
    add_flags(app.cli(), flags);
    bool sums = false, color_index = false;
    double display_gamma = 1.0;
    std::string ref_model = "area";
    app.cli().add_flag("--line-sums", sums,
                       "also draw each line and point alone and report its summed alpha against "
                       "its exact area (--json: per_primitive)");
    app.cli().add_flag("--srgb", flags.settings.srgb,
                       "an sRGB framebuffer with GL_FRAMEBUFFER_SRGB: blending in linear space, "
                       "stored sRGB-encoded (the files hold the encoded values)");
    app.cli()
        .add_option("--display-gamma", display_gamma,
                    "the image files show what a 2.2 display with this gamma correction shows: "
                    "each stored value v written as v^(1/G) (1: the framebuffer as it is)")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 4.0));
    app.cli().add_flag("--color-index", color_index,
                       "emulate colour-index antialiasing: no blending, the coverage (4 bits) "
                       "picks one of 16 ramp entries from the background to the line's colour");
    app.cli()
        .add_option("--ref-model", ref_model,
                    "the model --ref-out and --diff-out show: area (render_composited, what "
                    "is judged), beam (the Gaussian beam model), exact (the visible-area image)")
        ->capture_default_str()
        ->check(CLI::IsMember({"area", "beam", "exact"}));

    return app.run(argc, argv, [&](SampleApp& app) {
        const bool srgb = flags.settings.srgb;
        if (color_index && srgb)
            throw BadInput("--color-index with --srgb: colour-index mode has no sRGB framebuffer");
        const auto run = start(app, flags);
        Run& r = *run;
        if (srgb) r.out.settings["srgb"] = true;
        if (color_index) r.out.settings["color_index"] = true;
        r.out.frame_ms = app.time_frames([&] {
            r.out.image =
                color_index ? index_frame(*r.ctx, *r.technique, r.scene) : r.technique->frame();
        });
        // --srgb: the framebuffer holds encode(linear composite); judge in the stored values.
        judge(app, r, [srgb](Image im) {
            if (srgb)
                for (std::size_t k = 0; k < im.rgba.size(); ++k)
                    if (k % 4 != 3) im.rgba[k] = float(srgb_encode(im.rgba[k]));
            return im;
        });
        std::optional<Image> aliased;
        if (!app.options().aliased_out.empty()) aliased = app.aliased_image(*r.ctx, r.scene);
        // Each line's own exact footprint (the triangles opaque), shared by the three measures.
        const std::vector<ref::Footprint> prints = ref::footprints(
            r.ws, r.scene, {.opaque_triangles = true, .threads = app.options().threads});
        r.j["gamma"] = gamma_measures(r, srgb, prints);
        color_index_measures(r, prints);
        if (sums) r.j["per_primitive"] = line_sums(r, prints);
        // The files are written once every GL step is done: a GL error above leaves none.
        // --display-gamma G: the files hold v^(1/G), what the display's correction sends.
        // --ref-model: which model --ref-out and --diff-out show (the judgement stays the area
        // composite).
        Outcome shown = r.out;
        if (ref_model == "beam") shown.reference = r.beam;
        if (ref_model == "exact") { // its alpha is the scene's, not blended: colour only
            shown.reference = r.exact.image;
            for (Image* im : {&shown.image, &shown.reference})
                for (std::size_t k = 3; k < im->rgba.size(); k += 4)
                    im->rgba[k] = 1;
        }
        auto correct = [&](Image& im) {
            if (display_gamma == 1.0) return;
            for (std::size_t k = 0; k < im.rgba.size(); ++k)
                if (k % 4 != 3) im.rgba[k] = std::pow(im.rgba[k], float(1 / display_gamma));
        };
        correct(shown.image);
        correct(shown.reference);
        if (aliased) correct(*aliased);
        app.write_outputs(shown, aliased);
        return finish(app, r);
    });
}

} // namespace

int main(int argc, char** argv) {
    return program_main(argc, argv, program);
}
