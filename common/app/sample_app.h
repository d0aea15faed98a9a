// The plumbing every sample shares: command line, scene choice, GL context, timing, judging the
// output against the reference, writing files and the one-line JSON result.
//
// A sample's main() declares its own flags on cli(), then calls run() with its body; the body
// checks what its frame needs (require_frame), renders with the technique and hands an Outcome
// to finish(). finish() is a sequence of steps a sample may also call one by one: judge(),
// aliased_image(), write_outputs(), result_json(), print_result(), exit_status(). Errors map to
// exit statuses: bad input 2, missing capability 77 (SKIP), a GL error, a failed write or a
// missed --check 1 (core/errors.h). Every output path is checked before the body runs, and the
// files are written all or nothing. Which runs leave files:
//   - a --check failure (exit 1) is a judgement, not a failed run: every image asked for IS
//     written (they are the evidence of the miss), before the verdict;
//   - bad input (exit 2), a SKIP (77), a GL error or a failed write (exit 1: a full disk, a
//     file-size limit) leave none of the files, not even a temporary.
#pragma once

#include "core/timing.h" // median, for the frame times
#include "gl/caps.h"     // DrawTarget
#include "gl/context.h"
#include "image/compare.h"
#include "image/image.h"
#include "patterns/filter.h"
#include "reference/reference.h"
#include "scene/scene.h"

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace aa {

struct CommonOptions {
    std::string backend;        // osmesa | egl (default: osmesa where built, else egl)
    std::string device;         // EGL device index or name substring
    std::string scene_file;     // --scene FILE
    std::string builtin;        // --builtin NAME (a built-in scene instead of the sample's default)
    std::string out;            // --out F.png|F.exr: the antialiased image
    std::string ref_out;        // --ref-out: the reference image
    std::string diff_out;       // --diff-out: heatmap of |out - reference|
    std::string aliased_out;    // --aliased-out: the same scene with one sample at the centre
    std::string prediction_out; // --prediction-out: the emulation's image (what GL must give)
    bool json = false;          // --json: one line of JSON on stdout
    bool caps = false;          // --caps: print the capability probe and exit
    bool check = false;         // --check: exit 1 when GL output misses the emulation prediction
    int repeat = 3;             // --repeat: timed frames; the median is reported
    int threads = 0;            // reference threads (0 = all cores)
    bool keep_alpha = false;    // --keep-alpha: the framebuffer's alpha in the files, not 1
};

// The --diff-out heatmap's colour scale, the same for every image so that diffs compare by eye
// (printed in --json as diff_scale and diff_noise_floor). Full scale 1/4 of the range: an edge
// error of one sample in four is white and smaller ones stay visible. Noise floor: half an 8-bit
// step (plus float slack), the rounding any 8-bit output has against the float reference; errors
// at or under it are black.
inline constexpr double kDiffFullScale = 0.25;
inline constexpr double kDiffNoiseFloor = 0.51 / 255.0;

// What a sample produced, for finish() to judge and report.
struct Outcome {
    std::string technique;   // e.g. "accum_jitter"
    nlohmann::json settings; // the flags that shaped the image (samples, pattern, filter, ...)
    Image image;             // the technique's output (as read back; float)
    int samples_per_pixel = 1;
    std::vector<double> frame_ms; // one per timed repeat
    Image reference;              // the ideal image to judge against (exact box or filtered)
    std::vector<std::uint8_t> edge_mask;
    std::string reference_kind = "exact-box";
    // What a correct GL must output for this technique (reference emulation with the same
    // sample positions and weights), and the agreement demanded of it.
    std::optional<Image> prediction;
    double prediction_tolerance = 2.0 / 255.0; // per pixel, max channel
    double prediction_min_fraction = 0.99;     // of pixels within tolerance
};

// The Outcome judged: against the reference, and against the prediction when there is one.
struct Judgement {
    Comparison reference;
    std::optional<Comparison> prediction;
    double fraction_within = 1.0; // of pixels within prediction_tolerance
    bool prediction_ok = true;
};

// What a sample's frame needs, checked by require_frame() before any work.
struct FrameNeeds {
    int width = 0, height = 0; // the largest render target or viewport it draws into
    // GL memory per output pixel (targets, read-backs), besides what every sample holds
    // (images, reference; SampleApp adds that).
    double gl_bytes_per_pixel = 0;
    // The RGBA32F target it needs (float sums, a float result), 0 x 0 for none: require_frame
    // asks the driver for one, since a driver may cap a texture's bytes below its size limits.
    int float_width = 0, float_height = 0;
};

class SampleApp {
  public:
    SampleApp(std::string name, std::string description);

    CLI::App& cli() { return cli_; }
    const CommonOptions& options() const { return opt_; }
    const std::string& name() const { return name_; }

    // Parses argv, runs body, prints errors as one line and returns the exit status.
    int run(int argc, char** argv, const std::function<int(SampleApp&)>& body);

    // The scene to render: --scene FILE, else --builtin NAME, else the sample's default.
    Scene scene(const std::function<Scene()>& sample_default) const;
    // A context of the scene's size on the chosen backend, once the frame is known to fit: a
    // run that needs more memory than the process may have, or a frame larger than the
    // driver's limits (asked on a 16 x 16 context first: at 11600^2 the frame's own context
    // alone takes seconds and gigabytes), is refused with Unavailable (SKIP) before any work.
    std::unique_ptr<gl::Context> context(const Scene& scene, const FrameNeeds& needs,
                                         bool accum_buffer = false) const;
    gl::Backend backend() const;

    // Emulation options that predict this driver's output (ref::render_emulated): its rule for
    // samples exactly on an edge (any of the four) and its vertex snapping, both measured by
    // drawing into the target the passes use (never assumed: softpipe reports 4 subpixel bits
    // and snaps nothing); RGBA8 quantisation of every pass; --threads. Where no model holds (an
    // inconsistent rule, snapping on no 1/2^b grid): under --check, Unavailable ("cannot
    // predict: why", exit 77); without it, empty, saying so on stderr.
    std::optional<ref::EmulateOptions> emulation(gl::Context& ctx, gl::DrawTarget passes_target,
                                                 ref::Geometry geometry) const;

    // Runs `frame` --repeat times (after one untimed warm-up), returning each frame's ms.
    // `frame` must finish its GL work (glFinish or a read-back) before returning.
    std::vector<double> time_frames(const std::function<void()>& frame) const;

    // The ideal image a technique with this reconstruction filter converges to: the exact box
    // reference, or the filtered one for tent/Gaussian; the edge mask always from the exact one.
    void set_reference(Outcome& outcome, const Scene& scene, const Filter& filter) const;

    // The memory a run of `scene` is estimated to need, for require_frame and the README.
    double estimated_bytes(const Scene& scene, const FrameNeeds& needs) const;

    // --- finish() and its steps ---
    // Compares the image with the reference and the prediction. With AA_FAULT=check-miss in
    // the environment the prediction counts as missed (a test hook, tests/output_files.py).
    Judgement judge(const Outcome& outcome) const;
    // The aliased image every sample writes for --aliased-out: the scene drawn once with its
    // own projection, one sample at each pixel centre, into an RGBA8 target of the scene's size.
    Image aliased_image(gl::Context& ctx, const Scene& scene) const;
    // What that aliased image must be (the emulation with one sample at each pixel centre and
    // this driver's edge rule, gl/caps.h), or the exact image where no rule is known: the
    // opaque base that coverage-as-alpha samples (smooth_lines, texture_brush) blend onto.
    Image predicted_aliased(gl::Context& ctx, const Scene& scene) const;
    // Writes every requested image (--out, --ref-out, --diff-out, --prediction-out and
    // `aliased` for --aliased-out), all or nothing.
    void write_outputs(const Outcome& outcome, const std::optional<Image>& aliased) const;
    // The --json line.
    nlohmann::json result_json(const Outcome& outcome, const Judgement& judgement,
                               const Scene& scene, const gl::Context& ctx) const;
    // Prints the result: the JSON line with --json, a few lines of text otherwise.
    void print_result(const Outcome& outcome, const Judgement& judgement, const Scene& scene,
                      const gl::Context& ctx) const;
    // 1 when --check and the prediction was missed (saying so on stderr), else 0.
    int exit_status(const Judgement& judgement) const;
    // All of the above in order; returns the exit status. Under --check an Outcome without a
    // prediction is refused (Unavailable: SKIP, exit 77) before anything is written.
    int finish(const Outcome& outcome, const Scene& scene, gl::Context& ctx) const;

  private:
    // context()'s checks. require_memory: the estimated memory against what the process may
    // have (a context of the scene's size alone takes 12 bytes a pixel). require_frame: the
    // frame against GL_MAX_VIEWPORT_DIMS, GL_MAX_RENDERBUFFER_SIZE, GL_MAX_TEXTURE_SIZE and an
    // RGBA32F target (FrameNeeds::float_width) the driver will really create, on `ctx`.
    void require_memory(const Scene& scene, const FrameNeeds& needs) const;
    void require_frame(gl::Context& ctx, const FrameNeeds& needs) const;

    std::string name_;
    CLI::App cli_;
    CommonOptions opt_;
};

} // namespace aa
