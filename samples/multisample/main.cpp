// multisample — full-scene antialiasing by multisampling (book section 10.2.3).
//
// The scene is drawn ONCE into a framebuffer that keeps N colour and depth samples per pixel,
// at positions the driver chooses; a primitive covers each sample it contains, and the
// fragment's colour is stored in every covered sample. The resolve (glBlitFramebuffer into a
// single-sampled target) averages each pixel's samples: a box filter over the pixel. Unlike
// accumulation the geometry is not moved: the samples are.
//
// `--passes K` combines multisampling with accumulation (10.2.2): K passes of the N-sample target,
// each with the image moved by its own sub-pixel offset, resolved and accumulated with weight
// 1/K, so the pixel sees K x N positions: the only way past the driver's sample count.
//
// `--resolve` picks the resolve: `blit` (glBlitFramebuffer, the driver's box) or a shader that
// reads every sample of the pixel and of its neighbours (texelFetch on a multisample texture)
// and weights each by the reconstruction filter at its distance from the pixel centre: `box`
// (the blit's filter, as a shader), `tent` or `gaussian` (wider than a pixel; judged against
// the filtered reference). A wide filter needs the samples of pixels beyond the window's
// border, so the scene is drawn with that many pixels of apron on every side.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/accumulator.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/grating_surface.h"
#include "gl/msaa_resolve.h"
#include "gl/scene_renderer.h"
#include "gl/sprite_surface.h"
#include "patterns/edge_measure.h"
#include "reference/procedural.h"
#include "reference/reference.h"
#include "scene/builtin.h"
#include "scene/jitter.h"

#include <algorithm>
#include <numeric>
#include <optional>

#include <string>
#include <vector>

using namespace aa;

namespace {

// The largest --samples the flag accepts; what the driver grants is checked at run time.
constexpr int kMaxAskedSamples = 256;
// The largest --passes: 16 passes of 4 samples make 64 positions.
constexpr int kMaxPasses = 16;

// The resolve's filter: blit and box are the pixel's own box; tent and Gaussian are the
// suite's filters (patterns/filter.h).
Filter resolve_filter(const std::string& resolve) {
    return resolve == "blit" ? Filter::box() : filter_from_name(resolve);
}

// The samples the resolve sums, as the reference's emulation takes them: every sample of the
// pixel and of its neighbours within the filter's reach, at the driver's positions, weighted by
// the filter at its offset from the pixel centre and normalised (the positions are the same in
// every pixel, so the weights are too). A single-sampled target samples the pixel centre.
std::vector<ref::Sample> resolve_samples(const std::vector<glm::vec2>& positions,
                                         const Filter& filter) {
    if (positions.empty()) return {ref::Sample{{0.5, 0.5}, 1.0, 0.0}};
    const int reach = gl::msaa_resolve_apron(filter);
    std::vector<ref::Sample> samples;
    double total = 0.0;
    for (int b = -reach; b <= reach; ++b)
        for (int a = -reach; a <= reach; ++a)
            for (const glm::vec2& p : positions) {
                const glm::dvec2 at = glm::dvec2(a, b) + glm::dvec2(p);
                const double w = filter.eval(at.x - 0.5, at.y - 0.5);
                if (w <= 0.0) continue;
                samples.push_back({at, w, 0.0});
                total += w;
            }
    for (ref::Sample& s : samples)
        s.weight /= total;
    return samples;
}

// The K pass offsets of MSAA with accumulation: pass k moves the image by o_k, so its samples
// see the scene at p_s - o_k, and the pixel sees the union of K copies of the driver's pattern.
// Every p_s - o_k must stay inside the pixel, or the pixel would average scene points of its
// neighbours (a wider filter than the box it is judged against); with the driver's positions
// spread over [1/8, 7/8] (llvmpipe) that leaves offsets in a box 1/N wide, so the K N
// positions form N clusters whatever the choice (the page measures what that costs). Within
// it the offsets start as an N-rooks set of step 1/(K N) centred on zero (x in pass order, y in
// the order k -> (g k) mod K, g coprime to K, the best g), then kRefineSweeps sweeps re-choose
// each offset on the lattice of step 1/(K N) given the others, keeping only improvements of
// the edge-coverage error (patterns/edge_measure.h) of the K N positions. Deterministic (ties
// keep the earlier candidate). The steps are multiples of
// 1/256 px while K N divides 256, so moving the geometry by o_k commutes with GL's 1/256 vertex
// snapping and the emulation with fixed geometry at p_s - o_k predicts the passes exactly.
struct PassOffsets {
    std::vector<glm::dvec2> offsets;   // per pass, in pixels
    std::vector<glm::dvec2> positions; // p_s - o_k, pass-major
    EdgeError edge;                    // of `positions`, on the full edge set
};
constexpr int kRefineSweeps = 2;

std::vector<glm::dvec2> union_of(const std::vector<glm::vec2>& driver,
                                 const std::vector<glm::dvec2>& offsets) {
    std::vector<glm::dvec2> positions;
    for (const glm::dvec2& o : offsets) {
        for (const glm::vec2& p : driver)
            positions.push_back(glm::dvec2(p) - o);
        if (driver.empty()) positions.push_back(glm::dvec2(0.5) - o);
    }
    return positions;
}

PassOffsets pass_offsets(const std::vector<glm::vec2>& driver, int passes) {
    if (passes == 1) return {{{0.0, 0.0}}, union_of(driver, {{0.0, 0.0}}), {}}; // nothing to place
    const int n = std::max<int>(1, int(driver.size()));
    const int cells = n * passes; // candidates per axis
    const double step = 1.0 / cells;
    // A coarse edge set (every 4 degrees, 16 offsets) ranks the candidates; the result is
    // measured on the full one.
    const EdgeSet coarse = make_edge_set(45, 16);
    std::vector<glm::dvec2> chosen;
    double chosen_e = 0.0;
    for (int g = 1; g <= passes; ++g) { // the rooks start
        if (std::gcd(g, passes) != 1) continue;
        std::vector<glm::dvec2> rooks;
        const double centre = (passes - 1) / 2.0;
        for (int k = 0; k < passes; ++k)
            rooks.push_back({(k - centre) * step, ((g * k) % passes - centre) * step});
        const double e = edge_error(union_of(driver, rooks), coarse).rms;
        if (chosen.empty() || e < chosen_e) chosen = rooks, chosen_e = e;
    }
    auto inside = [&](glm::dvec2 o) {
        for (const glm::dvec2& q : union_of(driver, {o}))
            if (q.x < 0.0 || q.x >= 1.0 || q.y < 0.0 || q.y >= 1.0) return false;
        return true;
    };
    auto best_for = [&](std::size_t slot) {
        glm::dvec2 best_o = chosen[slot];
        double best_e = edge_error(union_of(driver, chosen), coarse).rms;
        for (int j = 0; j < cells; ++j)
            for (int i = 0; i < cells; ++i) {
                const glm::dvec2 o{(i - cells / 2) * step, (j - cells / 2) * step};
                if (!inside(o)) continue;
                chosen[slot] = o;
                const double e = edge_error(union_of(driver, chosen), coarse).rms;
                if (e < best_e) best_e = e, best_o = chosen[slot];
            }
        chosen[slot] = best_o;
    };
    for (int sweep = 0; sweep < kRefineSweeps; ++sweep)
        for (std::size_t k = 0; k < chosen.size(); ++k)
            best_for(k);
    PassOffsets result{chosen, union_of(driver, chosen), {}};
    result.edge = edge_error(result.positions, make_edge_set());
    return result;
}

// The coverage controls of 10.2.3, applied around the scene's draw (clears are not masked):
//   --sample-mask M        glSampleMaski(0, M): only the samples whose bit is set are written
//   --sample-coverage V    glSampleCoverage(V): the driver covers about V N of the N samples,
//                          which ones being its choice (implementation-defined)
//   --alpha-to-coverage    GL_SAMPLE_ALPHA_TO_COVERAGE: the fragment's alpha picks the count
struct CoverageControls {
    std::optional<unsigned> sample_mask;
    std::optional<double> sample_coverage;
    bool alpha_to_coverage = false;

    bool any() const { return sample_mask || sample_coverage || alpha_to_coverage; }
    // Only the mask is predictable: the others leave the choice of samples to the driver.
    bool predictable() const { return !sample_coverage && !alpha_to_coverage; }

    void enable(const gl::Functions& gl) const {
        if (sample_mask) {
            gl.Enable(GL_SAMPLE_MASK);
            gl.SampleMaski(0, GLbitfield(*sample_mask));
        }
        if (sample_coverage) {
            gl.Enable(GL_SAMPLE_COVERAGE);
            gl.SampleCoverage(GLfloat(*sample_coverage), GL_FALSE);
        }
        if (alpha_to_coverage) gl.Enable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    }
    void disable(const gl::Functions& gl) const {
        gl.Disable(GL_SAMPLE_MASK);
        gl.Disable(GL_SAMPLE_COVERAGE);
        gl.Disable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    }
};

// The smooth flags while multisampling (--smooth-flags): the spec makes GL_LINE_SMOOTH,
// GL_POLYGON_SMOOTH and GL_POINT_SMOOTH have no effect while GL_MULTISAMPLE is on and the
// target has samples, and flags enabled and disabled again must leave nothing behind (Mesa
// clears them in its rasterizer state while multisampling: st_atom_rasterizer.c). `during`
// keeps them on through the draw, `before` turns them on and off again before it: both must
// give the very bytes of a run without them (checks.py), or the driver leaks smooth state into
// multisampling.
void smooth_flags(const gl::Functions& gl, bool on) {
    for (GLenum flag : {GL_LINE_SMOOTH, GL_POLYGON_SMOOTH, GL_POINT_SMOOTH})
        (on ? gl.Enable : gl.Disable)(flag);
}

// What the sample mask does to the prediction: sample s of every pass (index s of the driver's
// positions; the blit's samples are pass-major, N to a pass) is written only when bit s is set,
// and a sample not written keeps the clear colour.
Image masked_prediction(const Scene& scene, std::vector<ref::Sample> samples, int n, unsigned mask,
                        const ref::EmulateOptions& options) {
    double kept_background = 0.0;
    std::vector<ref::Sample> written;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        if (mask >> (k % n) & 1u)
            written.push_back(samples[k]);
        else
            kept_background += samples[k].weight;
    }
    Image image = written.empty() ? Image(scene.width, scene.height)
                                  : ref::render_emulated(scene, written, options);
    // The clear colour as the RGBA8 samples store it.
    glm::dvec4 bg = scene.background;
    if (options.pass_quantization_bits == 8)
        for (int c = 0; c < 4; ++c)
            bg[c] = quantize8(float(bg[c]));
    for (std::size_t i = 0; i < image.rgba.size(); ++i)
        image.rgba[i] += float(kept_background * bg[int(i % 4)]);
    return image;
}

} // namespace

int main(int argc, char** argv) {
    SampleApp app("multisample",
                  "Multisample antialiasing, resolved by blit or shader (book 10.2.3)");
    int samples = 4;
    std::string resolve = "blit";
    int passes = 1;
    CoverageControls controls;
    std::string smooth = "off";
    std::optional<double> grating_period;
    bool sample_shading = false;
    bool sprite_demo = false;
    std::optional<unsigned> shader_mask;
    app.cli()
        .add_option("--samples", samples,
                    "samples per pixel asked of the driver (it may grant another count; "
                    "1 = single-sampled); above GL_MAX_SAMPLES: SKIP")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxAskedSamples));
    app.cli()
        .add_option("--resolve", resolve,
                    "blit (glBlitFramebuffer) or a shader resolve over the samples with the "
                    "box, tent or gaussian filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"blit", "box", "tent", "gaussian"}));
    app.cli()
        .add_option("--passes", passes,
                    "K > 1: K jittered passes of the multisampled target, resolved by blit and "
                    "accumulated (float FBO), K x N positions per pixel")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPasses));
    app.cli()
        .add_option("--sample-mask", controls.sample_mask,
                    "glSampleMaski(0, MASK) during the draw: bit s lets sample s be written")
        ->check(CLI::Range(1u, 0xffffffffu));
    app.cli()
        .add_option("--sample-coverage", controls.sample_coverage,
                    "glSampleCoverage(V) during the draw (no prediction: the driver picks the "
                    "samples)")
        ->check(CLI::Range(0.0, 1.0));
    app.cli()
        .add_option("--smooth-flags", smooth,
                    "off, during (GL_*_SMOOTH on through the draw) or before (on and off again "
                    "before it): neither may change the image")
        ->capture_default_str()
        ->check(CLI::IsMember({"off", "during", "before"}));
    app.cli()
        .add_option("--grating", grating_period,
                    "interior aliasing: draw a cosine grating of this period (px, 30 degrees) "
                    "over the window instead of the scene, judged against its exact average")
        ->check(CLI::Range(0.5, 1e6));
    app.cli().add_flag("--sample-shading", sample_shading,
                       "GL_SAMPLE_SHADING with glMinSampleShading(1): shade once per sample");
    app.cli().add_flag("--sprite", sprite_demo,
                       "draw a soft-edged round sprite (alpha 1 to 0 across a wide band) over the "
                       "window instead of the scene: the coverage demos' surface");
    app.cli()
        .add_option("--shader-sample-mask", shader_mask,
                    "with --sprite: its fragment shader writes gl_SampleMask[0] = MASK")
        ->check(CLI::Range(1u, 0x7fffffffu));
    app.cli().add_flag("--alpha-to-coverage", controls.alpha_to_coverage,
                       "GL_SAMPLE_ALPHA_TO_COVERAGE during the draw (no prediction)");

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        const Filter filter = resolve_filter(resolve);
        const bool shader_resolve = resolve != "blit";
        if (shader_resolve && samples < 2)
            throw BadInput("--resolve " + resolve +
                           ": a shader resolve reads the samples of a multisampled target, and "
                           "--samples 1 asks for none (ask 2 or more, or use --resolve blit)");
        if (shader_resolve && passes > 1)
            throw BadInput("--passes " + std::to_string(passes) + " with --resolve " + resolve +
                           ": accumulated passes are resolved by blit (use --resolve blit)");
        if (controls.any() && samples < 2)
            throw BadInput("--sample-mask, --sample-coverage and --alpha-to-coverage act on the "
                           "samples of a multisampled target: --samples 1 asks for none");
        if (controls.sample_mask && shader_resolve)
            throw BadInput("--sample-mask with --resolve " + resolve +
                           ": the masked prediction is made for the blit (use --resolve blit)");
        if (!controls.predictable() && app.options().check)
            throw BadInput("--check with --sample-coverage or --alpha-to-coverage: which "
                           "samples the driver covers is its own choice, so nothing predicts it");
        if (grating_period && (shader_resolve || passes > 1 || controls.any()))
            throw BadInput("--grating: the interior-aliasing study is drawn once and resolved by "
                           "blit (no --resolve filter, --passes or coverage controls)");
        if (shader_mask && !sprite_demo)
            throw BadInput("--shader-sample-mask: the mask is written by the sprite's shader "
                           "(add --sprite)");
        if (sprite_demo && (grating_period || shader_resolve || passes > 1))
            throw BadInput("--sprite: the coverage demo is drawn once and resolved by blit (no "
                           "--grating, --resolve filter or --passes)");
        if ((shader_mask && controls.any()) || (sprite_demo && controls.sample_mask))
            throw BadInput("--shader-sample-mask with --sample-mask, --sample-coverage or "
                           "--alpha-to-coverage: one coverage control at a time");
        if (shader_mask && samples < 2)
            throw BadInput("--shader-sample-mask acts on the samples of a multisampled target: "
                           "--samples 1 asks for none");
        const int apron = gl::msaa_resolve_apron(filter);
        const int target_w = scene.width + 2 * apron, target_h = scene.height + 2 * apron;

        // GL memory per output pixel (estimated from the formats, not measured): N samples of
        // RGBA8 colour and depth24/stencil8 (8 B each) over the apron'd target, and the
        // resolve's target: RGBA8 for the blit, RGBA32F for the shader (16 B).
        const double apron_share =
            double(target_w) * target_h / (double(scene.width) * scene.height);
        // With --passes, the accumulator's float FBO path besides (accum_jitter's 124 B).
        const bool floats = shader_resolve || passes > 1;
        const FrameNeeds needs{target_w, target_h,
                               8.0 * samples * apron_share + (shader_resolve ? 16.0 : 4.0) +
                                   (passes > 1 ? 124.0 : 0.0),
                               floats ? scene.width : 0, floats ? scene.height : 0};
        auto ctx = app.context(scene, needs);
        const int max_samples = gl::max_samples(*ctx);
        if (samples > 1 && samples > max_samples)
            throw Unavailable("--samples " + std::to_string(samples) +
                              ": the driver's GL_MAX_SAMPLES is " + std::to_string(max_samples));
        gl::SceneRenderer renderer(*ctx, scene);
        const Projection view =
            widened_projection(scene.projection, apron, scene.width, scene.height);
        gl::Framebuffer msaa(*ctx, {.width = target_w,
                                    .height = target_h,
                                    .samples = samples,
                                    .color = gl::ColorFormat::RGBA8,
                                    .depth = true,
                                    .color_texture = shader_resolve});
        const std::vector<glm::vec2> positions = gl::sample_positions(msaa);
        std::optional<gl::Framebuffer> resolved;
        std::optional<gl::ShaderResolve> shader;
        if (shader_resolve)
            shader.emplace(*ctx, filter, positions, scene.width, scene.height);
        else
            resolved.emplace(*ctx, gl::FramebufferConfig{.width = scene.width,
                                                         .height = scene.height,
                                                         .samples = 1,
                                                         .color = gl::ColorFormat::RGBA8,
                                                         .depth = false});
        const gl::Functions& gl = ctx->gl();
        if (sample_shading && !gl.MinSampleShading)
            throw Unavailable("--sample-shading: glMinSampleShading (GL 4.0) is missing");
        // The interior-aliasing surface, 30 degrees so that neither axis lines up with it.
        const ref::Grating grating = ref::Grating::stripes(grating_period.value_or(1.0), 30.0);
        std::optional<gl::GratingSurface> surface;
        if (grating_period) surface.emplace(*ctx, grating);
        // The sprite of the coverage demos: centred, alpha 1/2 at 0.3 of the smaller side, the
        // soft band 0.3 of it wide, so alpha ramps over tens of pixels.
        const double side = std::min(scene.width, scene.height);
        const gl::Sprite sprite{{scene.width / 2.0, scene.height / 2.0}, 0.3 * side, 0.3 * side};
        std::optional<gl::SpriteSurface> sprite_surface;
        if (sprite_demo) sprite_surface.emplace(*ctx, sprite, shader_mask);
        const PassOffsets jitter = pass_offsets(positions, passes);
        std::optional<gl::Accumulator> accum;
        // The best float path the context has (auto: no accumulation buffer was asked for).
        if (passes > 1) accum.emplace(*ctx, gl::AccumPath::Auto, scene.width, scene.height);

        // --- The technique: the scene drawn into the multisampled target, then resolved. ---
        // One pass into the multisampled target, with the coverage controls and smooth flags
        // the flags ask for around the draw.
        auto draw_multisampled = [&](const Projection& projection) {
            msaa.bind();
            gl.Enable(GL_MULTISAMPLE);
            renderer.clear(scene);
            if (smooth != "off") smooth_flags(gl, true);
            if (smooth == "before") smooth_flags(gl, false);
            controls.enable(gl);
            if (sample_shading) {
                gl.Enable(GL_SAMPLE_SHADING);
                gl.MinSampleShading(1.0f); // every sample shaded at its own position
            }
            if (surface)
                surface->draw(msaa.width(), msaa.height());
            else if (sprite_surface)
                sprite_surface->draw(msaa.width(), msaa.height());
            else
                renderer.draw(projection.matrix());
            if (sample_shading) gl.Disable(GL_SAMPLE_SHADING); // GL 4.0: unknown to softpipe
            controls.disable(gl);
            smooth_flags(gl, false);
        };

        // With --passes K: K jittered multisampled passes, each resolved and accumulated.
        auto render_accumulated = [&] {
            accum->reset();
            for (const glm::dvec2& offset : jitter.offsets) {
                const Projection moved =
                    jittered_projection(scene.projection, offset, scene.width, scene.height);
                draw_multisampled(moved);
                accum->begin_pass(); // binds the pass's 8-bit target: the blit resolves into it
                gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa.id());
                gl.BlitFramebuffer(0, 0, scene.width, scene.height, 0, 0, scene.width, scene.height,
                                   GL_COLOR_BUFFER_BIT, GL_NEAREST);
                accum->add(1.0 / passes);
            }
            ctx->check();
            return accum->result();
        };
        // One pass resolved by the shader or the blit.
        auto render_frame = [&] {
            if (accum) return render_accumulated(); // --passes K: K of these, accumulated
            draw_multisampled(view);
            if (shader) { // the filter-weighted sum over the samples of the pixel's neighbourhood
                shader->resolve(msaa);
                return shader->read();
            }
            // The blit: every pixel's samples averaged into the single-sampled target.
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa.id());
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved->id());
            gl.BlitFramebuffer(0, 0, scene.width, scene.height, 0, 0, scene.width, scene.height,
                               GL_COLOR_BUFFER_BIT, GL_NEAREST);
            ctx->check();
            return resolved->read_rgba();
        };
        // ------------------------------------------------------------------------------------

        std::vector<ref::Sample> emulated = resolve_samples(positions, filter);
        if (passes > 1) {
            emulated.clear();
            for (const glm::dvec2& q : jitter.positions)
                emulated.push_back({q, 1.0 / double(jitter.positions.size()), 0.0});
        }
        nlohmann::json where = nlohmann::json::array();
        for (const glm::vec2& p : positions)
            where.push_back({p.x, p.y});
        const int granted = std::max<int>(1, int(positions.size()));

        Outcome out;
        out.technique = "multisample";
        out.settings = {
            {"samples_asked", samples},
            {"samples_granted", granted},
            {"sample_positions", positions.empty() ? nlohmann::json::array({{0.5, 0.5}}) : where},
            {"resolve", resolve},
            {"filter", filter.name()}};
        if (passes > 1) {
            nlohmann::json offsets = nlohmann::json::array(), all = nlohmann::json::array();
            for (const glm::dvec2& o : jitter.offsets)
                offsets.push_back({o.x, o.y});
            for (const glm::dvec2& q : jitter.positions)
                all.push_back({q.x, q.y});
            out.settings["passes"] = passes;
            out.settings["accum"] = gl::to_string(accum->path());
            out.settings["pass_offsets"] = offsets;
            out.settings["effective_positions"] = all;
            out.settings["pattern_edge_rms"] = jitter.edge.rms;
        }
        if (controls.sample_mask) out.settings["sample_mask"] = *controls.sample_mask;
        if (controls.sample_coverage) out.settings["sample_coverage"] = *controls.sample_coverage;
        if (controls.alpha_to_coverage) out.settings["alpha_to_coverage"] = true;
        if (smooth != "off") out.settings["smooth_flags"] = smooth;
        if (sample_shading) out.settings["sample_shading"] = true;
        if (grating_period) out.settings["grating_period"] = *grating_period;
        if (sprite_demo) out.settings["sprite"] = true;
        if (shader_mask) out.settings["shader_sample_mask"] = *shader_mask;
        out.samples_per_pixel = granted * passes;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The ideal image (exact box, or filtered for tent and Gaussian), and what a correct GL
        // must output: the scene point sampled at the driver's positions in this pixel and its
        // neighbours, the geometry fixed, the fill rule measured in an FBO, each sample stored
        // as RGBA8, then weighted as the resolve weights them.
        if (grating_period) { // the grating's exact average, and shading at centre or samples
            out.reference = ref::render_grating(grating, scene.width, scene.height);
            out.reference_kind = "exact-grating";
            out.edge_mask.assign(std::size_t(scene.width) * scene.height, 0); // no edges
            std::vector<glm::dvec2> shaded_at{{0.5, 0.5}};
            if (sample_shading && !positions.empty())
                shaded_at.assign(positions.begin(), positions.end());
            out.prediction =
                ref::render_grating_sampled(grating, scene.width, scene.height, shaded_at, true);
            return app.finish(out, scene, *ctx);
        }
        if (sprite_demo) {
            // The ideal: the sprite blended OVER the background with its alpha (what blending,
            // which alpha-to-coverage stands in for, would show), alpha channel as OVER leaves
            // it. The prediction, where one exists: w of the N samples written (all, or the
            // shader mask's), each with white and the sprite's alpha at the pixel centre in
            // RGBA8, the others keeping the clear colour.
            const glm::dvec4 bg = scene.background;
            int written = granted;
            if (shader_mask) {
                written = 0;
                for (int k = 0; k < granted; ++k)
                    written += (*shader_mask >> k) & 1;
            }
            out.reference = Image(scene.width, scene.height);
            Image predicted(scene.width, scene.height);
            for (int j = 0; j < scene.height; ++j)
                for (int i = 0; i < scene.width; ++i) {
                    const double a = sprite.alpha({i + 0.5, j + 0.5});
                    const glm::dvec3 over = a + (1 - a) * glm::dvec3(bg);
                    out.reference.set(i, j, glm::vec4(glm::dvec4(over, a * a + (1 - a) * bg.a)));
                    const double w = double(written) / granted, aq = quantize8(float(a));
                    glm::dvec4 q;
                    for (int c = 0; c < 4; ++c)
                        q[c] = quantize8(float(bg[c]));
                    predicted.set(i, j, glm::vec4(w * glm::dvec4(1, 1, 1, aq) + (1 - w) * q));
                }
            out.reference_kind = "sprite-over";
            out.edge_mask.assign(std::size_t(scene.width) * scene.height, 0);
            if (controls.predictable()) out.prediction = std::move(predicted);
            return app.finish(out, scene, *ctx);
        }
        app.set_reference(out, scene, filter);
        auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed);
        if (eo && controls.sample_mask)
            out.prediction =
                masked_prediction(scene, emulated, granted, *controls.sample_mask, *eo);
        else if (eo && controls.predictable())
            out.prediction = ref::render_emulated(scene, emulated, *eo);
        // Tolerance and fraction: the suite's defaults (Outcome, issue 3: 2/255 on 99% of the
        // pixels), one 8-bit step for the samples' storage and one for the resolve's rounding.

        return app.finish(out, scene, *ctx);
    });
}
