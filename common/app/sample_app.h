// The plumbing every sample shares: command line, scene choice, GL context, timing, judging the
// output against the reference, writing files and the one-line JSON result.
//
// A sample's main() declares its own flags on cli(), then calls run() with its body; the body
// renders with the technique and hands an Outcome to finish(). Errors map to exit statuses:
// bad input 2, missing capability 77 (SKIP), GL or check failure 1 (core/errors.h).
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
};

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
    // A context of the scene's size on the chosen backend (Unavailable -> SKIP).
    std::unique_ptr<gl::Context> context(const Scene& scene, bool accum_buffer = false) const;
    gl::Backend backend() const;

    // Emulation options that predict this driver's output (ref::render_emulated): its rule for
    // samples exactly on an edge, measured by drawing into the target the passes use (never
    // assumed); RGBA8 quantisation of every pass; --threads. Empty, saying so on stderr,
    // when the driver follows neither top-left nor bottom-left: then no prediction is possible.
    std::optional<ref::EmulateOptions> emulation(gl::Context& ctx, gl::DrawTarget passes_target,
                                                 ref::Geometry geometry) const;

    // Runs `frame` --repeat times (after one untimed warm-up), returning each frame's ms.
    // `frame` must finish its GL work (glFinish or a read-back) before returning.
    std::vector<double> time_frames(const std::function<void()>& frame) const;

    // The ideal image a technique with this reconstruction filter converges to: the exact box
    // reference, or the filtered one for tent/Gaussian; the edge mask always from the exact one.
    void set_reference(Outcome& outcome, const Scene& scene, const Filter& filter) const;

    // finish() in steps a sample may call on their own: write the requested images, judge
    // the output, build the JSON result, print it, choose the exit status.
    struct Verdict {
        Comparison reference;      // output vs the ideal image (edge mask applied)
        nlohmann::json prediction; // null without a prediction, else its agreement figures
        bool prediction_ok = true; // true without a prediction
    };
    // --out, --ref-out, --diff-out, --prediction-out (each when given), and --aliased-out, the
    // scene drawn once with its own projection (one sample at each pixel centre) into the
    // context's default 8-bit framebuffer: the same aliased image for every sample.
    void write_images(const Outcome& outcome, const Scene& scene, gl::Context& ctx) const;
    Verdict judge(const Outcome& outcome) const;
    nlohmann::json result_json(const Outcome& outcome, const Verdict& verdict, const Scene& scene,
                               const gl::Context& ctx) const;
    // One line of JSON with --json, else a short human summary.
    void print(const Outcome& outcome, const Verdict& verdict, const nlohmann::json& result,
               const gl::Context& ctx) const;
    // kExitFailure when --check is given and the prediction missed, else kExitOk.
    int exit_status(const Verdict& verdict) const;

    // All of the above in order. Returns the exit status.
    int finish(const Outcome& outcome, const Scene& scene, gl::Context& ctx) const;

    // Writes an extra image if its path was given; no-op otherwise.
    void write_optional(const std::string& path, const Image& image) const;

  private:
    std::string name_;
    CLI::App cli_;
    CommonOptions opt_;
};

} // namespace aa
