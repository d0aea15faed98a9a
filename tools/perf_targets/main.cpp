// perf_targets — the suite's performance targets, measured as RATIOS within one run so that the
// numbers mean the same on a laptop, a CI box and a GPU server.
//
//   perf_targets --backend osmesa|egl --json OUT.json [--size 1024 --triangles 2000 --passes 16]
//                [--sweep]
//
// On the benchmark scene (built-in random2000: 1024^2, 2000 seeded triangles drawn from one
// vertex buffer) it measures, per accumulation variant (legacy glAccum where the backend has
// it; fbo = the float path as the samples use it, batched; fbo-k1 = the float path with one
// layer, one add per pass; fbo-blend = the GL 3.0 float path (texelFetch, additive blending),
// batched as fbo, with its frame time / fbo's printed after the table; --sweep adds other
// batch sizes K)
//   (a) N jittered passes with accumulation (accum_jitter::accumulate_jittered, ended by
//       accum.flush(): no read-back) / the same N passes without: the median over the
//       repeats of the ratio of two ADJACENT runs (paired, so slow drift of the machine's load
//       cancels), wall time; CPU time (the process's, llvmpipe's threads included) beside it
//                                                                          target <= 1.25
//       and, for batched variants, the floor: the same passes rendered into the K layers with
//       nothing added (frame_kept). The plain loop renders all N passes into ONE target, and
//       llvmpipe bins them into one scene whose 64x64 tiles stay in cache across the passes;
//       anything that keeps each pass somewhere of its own pays for leaving that. Measured
//       on llvmpipe 22.3 (16 passes, 2-core EPYC VM, plain = 1.0): separate FBOs per pass
//       (this floor) 1.21-1.33; one layered FBO, gl_Layer from the instance, one draw for all
//       passes 1.28-1.40; one 4096^2 atlas FBO, a viewport per pass 1.19; a 4x MSAA target,
//       one sample per pass by glSampleMaski 1.6; adding each pass inside the scene by
//       EXT_shader_framebuffer_fetch 2.5. So <= 1.25 leaves at most 0.06 for the adds, and
//       reading 16 layers back costs 0.15-0.3 on llvmpipe (~1 ms per layer). A compute-shader
//       add (64x1 groups, the sum updated in place) took 14.6 ms per 16 layers against the
//       fragment add's 18.9: 0.07 of a plain frame, not worth a second add path.
//   (b) bytes the accumulate step moves per second / memcpy's, both medians of runs
//       interleaved in the same loop (wall; per CPU-second beside it)     target >= 0.5
//       The bytes are those the step must touch (accum_frame_bytes_per_pixel): the batched
//       path moves ~5 B/pixel/pass instead of 37, so it is faster with less "bandwidth".
//   (c) exact reference (ref::render_exact) / the fastest N-pass GL accumulation render of (a)
//                                                                          target <= 1.0
//       and the reference's speed-up from 1 to 2 threads                  target >= 1.8
//   (d) peak memory (VmHWM, reset before each frame) of an N = 256-pass frame minus that of
//       an N = 16-pass frame (the frames of (a)), after one warm-up frame of each size
//                                                                          must not grow
//   (e) motion blur's static-scene optimisations (motion_blur::TimeLoop::accumulate, ended by
//       accum.flush(): no read-back) on a scene whose static part is heavy (8000 random
//       triangles, 512^2) and whose moving part is light (a turning 8-spoke wheel in front,
//       depth test on): frame time of `accum` and of `restore` / the full re-render (`none`),
//       N = 8 and 32 box time samples, medians of paired ratios             target <= 0.5
//   (f) multisampling, multisample::Technique::frame() (drawn, resolved, read back), paired
//       ratios of adjacent frames, wall time: one 4x MSAA frame (blit resolve) / one aliased
//       frame (the same technique with samples = 1)                         target <= 2.5
//       the same MSAA frame resolved by the box shader (resolve "box") / by the blit
//                                                                          target <= 1.2
//   (g) smooth lines on 10,000 lines, each frame read back: smooth (smooth_lines::Technique,
//       coverage driver) / aliased (its target and GL_LINES without smoothing), smooth /
//       16-pass accumulation (accum_jitter::Technique::frame()), exact-coverage shader
//       (smooth_lines::Technique, coverage shader) / driver smoothing (measure_smooth_lines)
//   (h) polygon_smooth's shader path (polygon_smooth::Technique::frame(), coverage Shader:
//       exact coverage, SRC_ALPHA_SATURATE, one pass) / one aliased pass, both read back, on
//       the benchmark scene and on a mesh of as many triangles              target <= 2
//   (i) texture brushes on 10,000 lines and 10,000 points, each frame read back: brush
//       (texture_brush::Technique, 16-texel brush) / driver smooth (smooth_lines::Technique,
//       coverage driver), brush / exact-coverage shader (coverage shader), the fixed-function
//       pipeline / the shader pipeline (measure_texture_brush)
// and prints a table and writes JSON {targets: [{id, name, measured, target, compare, unit,
// pass, detail}], measurements: {...}}. These are report numbers: the exit status says whether
// the MEASUREMENT worked (0), not whether a target was met.
#include "accum_jitter/technique.h"
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/memory.h"
#include "core/parallel.h"
#include "core/timing.h"
#include "gl/accumulator.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "motion_blur/technique.h"
#include "multisample/technique.h"
#include "patterns/patterns.h"
#include "polygon_smooth/technique.h"
#include "reference/reference.h"
#include "scene/builtin.h"
#include "scene/jitter.h"
#include "smooth_lines/technique.h"
#include "smooth_lines/window_strokes.h"
#include "texture_brush/technique.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sched.h>
#include <span>
#include <string>
#include <tuple>
#include <vector>

using namespace aa;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
    std::string backend = "osmesa";
    std::string device;
    std::string json_out;
    int size = 1024;
    int triangles = 2000;
    int passes = 16;
    int memory_passes = 256;
    int repeat = 11;
    int ref_repeat = 15;
    bool sweep = false;
};

// One accumulation configuration under test.
struct Variant {
    std::string name; // "legacy", "fbo", "fbo-k1", "fbo-k8", "fbo-blend"
    gl::AccumPath path = gl::AccumPath::FloatFbo;
    gl::AccumOptions options;
};

// Bytes the accumulate steps of one N-pass frame move per pixel: the data the accumulation
// must touch, from the layouts documented in gl/accumulator.h (what the driver adds on top is
// what the bandwidth ratio measures). Rendering the passes themselves is not counted: the
// plain loop of (a) does that too.
//   legacy   per pass: read the RGBA8 colour buffer (4 B), read and write Mesa's 4 x int16
//            accumulation buffer (8 + 8 B); per frame: its clear in reset() (8 B).
//   fbo K    per pass: read its RGBA8 layer once (4 B); per batch of K (ceil(N / K) of them):
//            write the RGBA32F sum (16 B) and, except for the first batch after reset(), read
//            the old one (16 B). fbo-blend the same (the blend reads the sum it writes).
double accum_frame_bytes_per_pixel(const gl::Accumulator& acc, int n) {
    if (acc.path() == gl::AccumPath::Legacy) return n * (4.0 + 8.0 + 8.0) + 8.0;
    const int batches = (n + acc.batch() - 1) / acc.batch();
    return n * 4.0 + batches * 16.0 + (batches - 1) * 16.0;
}

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double best(const std::vector<double>& v) {
    return *std::min_element(v.begin(), v.end());
}

// Wall and process CPU time of one call, in ms. CPU time counts every thread of the process
// (llvmpipe rasterises on its own threads), so it shows the work even when the neighbours on
// a shared machine stretch the wall clock.
struct Timing {
    double wall_ms = 0, cpu_ms = 0;
};

Timing timed(const std::function<void()>& f) {
    const double c0 = process_cpu_ms();
    const auto t0 = Clock::now();
    f();
    return {ms_since(t0), process_cpu_ms() - c0};
}

struct Series {
    std::vector<double> wall, cpu;
    void push(Timing t) { wall.push_back(t.wall_ms), cpu.push_back(t.cpu_ms); }
};

// `repeat` timed calls (ms) after one untimed warm-up (first-touch, shader compiles).
std::vector<double> time_runs(int repeat, const std::function<void()>& f) {
    f();
    std::vector<double> ms;
    for (int i = 0; i < repeat; ++i)
        ms.push_back(timed(f).wall_ms);
    return ms;
}

// The CPUs this process may run on.
std::vector<int> allowed_cpus() {
    std::vector<int> cpus;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    return cpus;
}

// While alive, the calling thread (and any thread it starts) runs only on `cpus`.
class PinnedTo {
  public:
    explicit PinnedTo(std::span<const int> cpus) {
        CPU_ZERO(&saved_);
        saved_ok_ = sched_getaffinity(0, sizeof saved_, &saved_) == 0;
        cpu_set_t set;
        CPU_ZERO(&set);
        for (int c : cpus)
            CPU_SET(c, &set);
        if (sched_setaffinity(0, sizeof set, &set) != 0)
            throw std::runtime_error(std::string("sched_setaffinity: ") + std::strerror(errno));
    }
    ~PinnedTo() {
        if (saved_ok_) sched_setaffinity(0, sizeof saved_, &saved_);
    }
    PinnedTo(const PinnedTo&) = delete;
    PinnedTo& operator=(const PinnedTo&) = delete;

  private:
    cpu_set_t saved_;
    bool saved_ok_ = false;
};

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

struct ProcMemory {
    long rss_kib = -1, hwm_kib = -1; // VmRSS, VmHWM
};

ProcMemory read_proc_memory() {
    ProcMemory m;
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);) {
        auto value = [&] { return std::stol(line.substr(line.find(':') + 1)); };
        if (line.rfind("VmRSS:", 0) == 0) m.rss_kib = value();
        if (line.rfind("VmHWM:", 0) == 0) m.hwm_kib = value();
    }
    return m;
}

// Sets VmHWM to the current VmRSS (Linux >= 4.0), so the next peak is that of what follows.
bool reset_peak_memory() {
    std::ofstream out("/proc/self/clear_refs");
    out << "5";
    out.flush();
    return bool(out);
}

// memcpy bandwidth in bytes moved per second (read + write counted, like the accumulate step's
// bytes): one copy of a buffer far larger than any cache. Called inside (b)'s loop, so it sees
// the same load as the accumulate steps it is compared with.
class MemcpyBench {
  public:
    MemcpyBench() : src_(kBytes, 1), dst_(kBytes, 0) {} // touched: no page faults timed
    double bytes_per_second() {
        const std::size_t probe = n_++ % kBytes; // a changed byte: the copy cannot be elided
        src_[probe] = static_cast<unsigned char>(n_);
        const auto t0 = Clock::now();
        std::memcpy(dst_.data(), src_.data(), kBytes);
        const double ms = ms_since(t0);
        if (dst_[probe] != src_[probe]) throw std::runtime_error("memcpy check failed");
        return bytes() / (ms / 1000.0);
    }
    double bytes() const { return 2.0 * double(kBytes); } // moved per copy: read + write

  private:
    static constexpr std::size_t kBytes = 128u << 20; // 128 MiB: past every last-level cache
    std::vector<unsigned char> src_, dst_;
    std::size_t n_ = 0;
};

Scene benchmark_scene(const Options& o) {
    if (o.size == 1024 && o.triangles == 2000) return builtin_scene("random2000");
    // Same generator and seed as random2000, triangle size scaled with the window so the
    // coverage per pixel stays comparable.
    return random_triangles_scene(o.size, o.size, o.triangles, 2000,
                                  std::max(4.0, 60.0 * o.size / 1024.0));
}

// GL side: one context, one renderer, the passes of a pattern, and the frame loops.
class GlBench {
  public:
    GlBench(const Options& o, const Scene& scene) : o_(o), scene_(scene) {
        gl::ContextConfig config;
        config.backend = gl::parse_backend(o.backend);
        config.width = scene.width;
        config.height = scene.height;
        config.device = o.device;
        // The accumulation buffer exists only on OSMesa (gl/context.h).
        config.accum_buffer = config.backend == gl::Backend::OSMesa;
        ctx_ = gl::create_context(config);
        renderer_ = std::make_unique<gl::SceneRenderer>(*ctx_, scene);
    }

    gl::Context& context() { return *ctx_; }

    // The variants this backend can run, their accumulators created (so sizes, batch caps and
    // shader compiles are settled before any timing). Batched variants whose batch the driver
    // capped to one already present are dropped.
    std::vector<Variant> available(const std::vector<Variant>& wanted,
                                   std::map<std::string, std::string>& why_not) {
        std::vector<Variant> out;
        std::map<int, std::string> seen; // float ones, by batch
        for (const Variant& v : wanted) {
            try {
                gl::Accumulator& acc = accumulator(v);
                if (v.path == gl::AccumPath::FloatFbo) {
                    const int key = acc.batch();
                    if (seen.count(key)) {
                        why_not[v.name] = "same configuration as " + seen[key];
                        continue;
                    }
                    seen[key] = v.name;
                }
                out.push_back(v);
            } catch (const Unavailable& e) {
                why_not[v.name] = e.what();
            }
        }
        return out;
    }

    gl::Accumulator& accumulator(const Variant& v) {
        auto& slot = accumulators_[v.name];
        if (!slot)
            slot = std::make_unique<gl::Accumulator>(*ctx_, v.path, scene_.width, scene_.height,
                                                     v.options);
        return *slot;
    }

    // N passes drawn into the default framebuffer, nothing accumulated: the baseline, the same
    // pass draws as frame_accumulated() without an accumulator.
    void frame_plain(int passes) {
        const auto& samples = passes_for(passes);
        ctx_->bind_default_framebuffer();
        for (const WeightedSample& s : samples)
            draw_pass(jittered(s));
        finish();
    }

    // The same N passes, each added into the accumulator: accum_jitter's loop itself
    // (accumulate_jittered). flush() ends the frame: every pass is in the GL sum, as result()
    // would need, without the read-back (glAccum(GL_RETURN) is not what (a) times).
    void frame_accumulated(const Variant& v, int passes) {
        gl::Accumulator& acc = accumulator(v);
        accum_jitter::accumulate_jittered(
            acc, scene_, passes_for(passes),
            [&](const glm::dmat4& jittered, const WeightedSample&) { draw_pass(jittered); });
        acc.flush();
        finish();
    }

    // The floor of any accumulation that keeps its passes apart: the same N passes, each into
    // the next of the batch's K layers as frame_accumulated() renders them, but nothing added
    // (the weights are dropped at the end of each batch, so no add is ever issued). Built from
    // the accumulator's steps rather than accumulate_jittered, which adds every pass: the
    // floor is that loop with its adds taken out. With N = K it also fills every layer with a
    // real pass for accumulate_only().
    void frame_kept(const Variant& v, int passes) {
        gl::Accumulator& acc = accumulator(v);
        const auto& samples = passes_for(passes);
        acc.reset();
        for (std::size_t i = 0; i < samples.size(); ++i) {
            acc.begin_pass();
            draw_pass(jittered(samples[i]));
            if ((int(i) + 1) % acc.batch() != 0)
                acc.add(0.0);
            else
                acc.reset();
        }
        acc.reset();
        finish();
    }

    // Only the accumulate steps: N adds of the passes already in the pass target(s).
    void accumulate_only(const Variant& v, int passes) {
        gl::Accumulator& acc = accumulator(v);
        const double w = 1.0 / passes;
        acc.reset();
        for (int i = 0; i < passes; ++i) {
            acc.begin_pass();
            acc.add(w);
        }
        acc.flush();
        finish();
    }

  private:
    const std::vector<WeightedSample>& passes_for(int n) {
        auto& v = passes_[n];
        // N-rooks supports every count, so 16 and 256 passes use the same family.
        if (v.empty()) v = weighted_samples(make_pattern("rooks", n), Filter::box());
        return v;
    }

    // accumulate_jittered's projection for the loops that cannot call it (the plain baseline
    // and the kept-only floor).
    glm::dmat4 jittered(const WeightedSample& s) const {
        return jittered_projection(scene_.projection, shift_for_sample_position(s.position),
                                   scene_.width, scene_.height)
            .matrix();
    }

    // accum_jitter's pass: clear, then the scene with the jittered projection.
    void draw_pass(const glm::dmat4& jittered) {
        renderer_->clear(scene_);
        renderer_->draw(jittered);
    }

    // The clocks stop only after the GL has done the work (llvmpipe defers rasterisation).
    void finish() {
        ctx_->make_current();
        ctx_->gl().Finish();
        ctx_->check();
    }

    const Options& o_;
    const Scene& scene_;
    std::unique_ptr<gl::Context> ctx_;
    std::unique_ptr<gl::SceneRenderer> renderer_;
    std::map<std::string, std::unique_ptr<gl::Accumulator>> accumulators_;
    std::map<int, std::vector<WeightedSample>> passes_;
};

// legacy, the default float path (what accum_jitter's --accum fbo gets), and the float path
// with one layer (one add per pass); --sweep adds other batch sizes. Paths the library does not
// have (the texelFetch reader, blended batches, term-by-term sums of equal weights) and their
// numbers are in common/gl/accumulator.md.
std::vector<Variant> wanted_variants(const Options& o) {
    using gl::AccumPath;
    std::vector<Variant> v = {{"legacy", AccumPath::Legacy, {}},
                              {"fbo", AccumPath::FloatFbo, {}},
                              {"fbo-k1", AccumPath::FloatFbo, {.batch = 1}},
                              {"fbo-blend", AccumPath::FloatBlend, {}}};
    if (!o.sweep) return v;
    for (int k : {2, 4, 8, 16, 24, 31})
        v.push_back({"fbo-k" + std::to_string(k), AccumPath::FloatFbo, {.batch = k}});
    return v;
}

struct Target {
    std::string id, name;
    double measured = 0, target = 0;
    std::string compare; // "<=" or ">="
    std::string unit;
    std::string detail;
    bool pass() const { return compare == "<=" ? measured <= target : measured >= target; }
};

nlohmann::json to_json(const Target& t) {
    return {{"id", t.id},         {"name", t.name},       {"measured", t.measured},
            {"target", t.target}, {"compare", t.compare}, {"unit", t.unit},
            {"pass", t.pass()},   {"detail", t.detail}};
}

template <class... A> std::string fmt(const char* format, A... args) {
    const int n = std::snprintf(nullptr, 0, format, args...);
    std::string s(std::size_t(std::max(n, 0)), '\0');
    std::snprintf(s.data(), s.size() + 1, format, args...);
    return s;
}

// What (c) measured of the exact reference.
struct ReferenceTimes {
    double ex1 = 0, ex2 = 0, ex_all = 0, speedup = 1;
    int cores = 1;
    std::size_t cpus = 1;
};

// (c), timings only: the exact reference on 1 and 2 threads.
ReferenceTimes measure_reference(const Options& o, const Scene& scene, nlohmann::json& meas) {
    // (c), measured first (before llvmpipe starts its threads): the exact reference on 1 and
    // 2 threads (bit-identical results, reference.h). This VM's two vCPUs run at different
    // speeds that change within seconds (a single-thread render measured 31 ms pinned to one and
    // 45 ms pinned to the other at the same moment), so an unpinned 1-thread time depends on
    // where the scheduler happened to put the main thread. Each repeat therefore times one
    // thread pinned to each of the two CPUs and then two threads on both, back to back; the
    // speed-up of that repeat is the harmonic mean of the two single-thread times over the
    // two-thread time (ideal: 2, whatever the two speeds), and the target uses the median.
    auto exact_run = [&](int threads) {
        return timed([&] {
                   const ref::ExactResult r = ref::render_exact(scene, {.threads = threads});
                   if (r.image.empty()) throw std::runtime_error("render_exact returned no image");
               })
            .wall_ms;
    };
    const std::vector<int> cpus = allowed_cpus();
    std::vector<double> ex1_ms, ex2_ms, speedups;
    if (cpus.size() >= 2) {
        const int pair[2] = {cpus[0], cpus[1]};
        auto pinned_run = [&](std::span<const int> on, int threads) {
            const PinnedTo pin(on);
            return exact_run(threads);
        };
        // Warm-up of each configuration: the first render of a thread touches fresh memory
        // (the image, its row scratch), which this VM backs slowly (the first of these took
        // 50-70 ms, the rest 30).
        pinned_run({pair, 1}, 1), pinned_run({pair + 1, 1}, 1), pinned_run(pair, 2);
        for (int r = 0; r < o.ref_repeat; ++r) {
            const double t_a = pinned_run({pair, 1}, 1), t_b = pinned_run({pair + 1, 1}, 1);
            const double t2 = pinned_run(pair, 2);
            ex1_ms.insert(ex1_ms.end(), {t_a, t_b});
            ex2_ms.push_back(t2);
            speedups.push_back(2.0 / (1.0 / t_a + 1.0 / t_b) / t2);
        }
    } else {
        exact_run(1);
        for (int r = 0; r < o.ref_repeat; ++r)
            ex1_ms.push_back(exact_run(1));
        ex2_ms = ex1_ms;
    }
    const double ex1 = best(ex1_ms), ex2 = best(ex2_ms);
    const double speedup = speedups.empty() ? 1.0 : median(speedups);
    const int cores = default_thread_count();
    const double ex_all =
        cores == 2 ? ex2
        : cores == 1
            ? ex1
            : best(time_runs(o.ref_repeat, [&] { ref::render_exact(scene, {.threads = 0}); }));
    meas["exact_ms_1_thread"] = ex1;
    meas["exact_ms_2_threads"] = ex2;
    meas["exact_ms_all_threads"] = ex_all;
    meas["exact_ms_1_thread_runs"] = ex1_ms; // alternately on the first and the second CPU
    meas["exact_ms_2_threads_runs"] = ex2_ms;
    meas["exact_speedups_1_to_2"] = speedups;
    meas["threads_available"] = cores;
    meas["cpus_available"] = cpus.size();
    return {ex1, ex2, ex_all, speedup, cores, cpus.size()};
}

void describe_variants(GlBench& bench, const std::vector<Variant>& variants, nlohmann::json& meas) {
    for (const Variant& v : variants) {
        const gl::Accumulator& acc = bench.accumulator(v);
        meas["variants"][v.name] = {{"path", gl::to_string(v.path)}, {"batch", acc.batch()}};
        std::fprintf(stderr, "  %-14s %s, batch %d\n", v.name.c_str(),
                     gl::to_string(v.path).c_str(), acc.batch());
    }
}

void measure_memory(const Options& o, GlBench& bench, const std::vector<Variant>& variants,
                    nlohmann::json& meas, std::vector<Target>& targets) {
    // (d) first of the GL measurements, before the timed loops. Per variant: one warm-up frame of
    // each size allocates what the path needs once (driver bins, llvmpipe's JIT of each shader
    // variant the first time it draws: a remainder batch of N mod K layers has its own), then
    // the peak is reset to the current RSS (/proc/self/clear_refs "5") before a 16-pass frame
    // and again before a 256-pass one: what is left is memory that grows with N.
    for (const Variant& v : variants) {
        bench.frame_accumulated(v, 16);
        const ProcMemory cold16 = read_proc_memory();
        bench.frame_accumulated(v, o.memory_passes);
        const ProcMemory cold_big = read_proc_memory();
        const bool reset16 = reset_peak_memory();
        bench.frame_accumulated(v, 16);
        const ProcMemory m16 = read_proc_memory();
        const bool reset_big = reset_peak_memory();
        bench.frame_accumulated(v, o.memory_passes);
        const ProcMemory mbig = read_proc_memory();
        const std::string big = std::to_string(o.memory_passes);
        meas["memory"][v.name] = {{"peak_reset", reset16 && reset_big},
                                  {"rss_kib_16", m16.rss_kib},
                                  {"hwm_kib_16", m16.hwm_kib},
                                  {"rss_kib_" + big, mbig.rss_kib},
                                  {"hwm_kib_" + big, mbig.hwm_kib},
                                  {"first_frames_hwm_kib_16", cold16.hwm_kib},
                                  {"first_frames_hwm_kib_" + big, cold_big.hwm_kib}};
        const double growth_mib = double(mbig.hwm_kib - m16.hwm_kib) / 1024.0;
        // 2 MiB: 240 extra passes, so any per-pass allocation kept alive of >= 8.5 KiB (far
        // less than one 1024^2 row block) shows; below that is allocator noise (measured 0).
        targets.push_back(
            {"d." + v.name,
             fmt("peak memory growth %d -> %d passes (%s)", 16, o.memory_passes, v.name.c_str()),
             growth_mib, 2.0, "<=", "MiB",
             fmt("VmHWM %ld -> %ld KiB, VmRSS %ld -> %ld KiB%s; first frames: VmHWM %ld -> %ld KiB",
                 m16.hwm_kib, mbig.hwm_kib, m16.rss_kib, mbig.rss_kib,
                 reset16 && reset_big ? " (peak reset before each)" : " (peak NOT resettable)",
                 cold16.hwm_kib, cold_big.hwm_kib)});
    }
}

// Returns the name and median frame time (ms) of the fastest variant.
std::pair<std::string, double> measure_overhead(const Options& o, GlBench& bench,
                                                const std::vector<Variant>& variants,
                                                nlohmann::json& meas,
                                                std::vector<Target>& targets) {
    const int N = o.passes;
    // (a) accumulation overhead. Each repeat runs the plain loop and then every variant, in
    // an order rotated per repeat, and keeps accum / plain of that repeat: a paired ratio.
    Series plain;
    std::map<std::string, Series> accum;
    std::map<std::string, std::vector<double>> ratio_wall, ratio_cpu, floor_ratio;
    bench.frame_plain(N); // warm-up
    for (int r = 0; r < o.repeat; ++r) {
        const Timing p = timed([&] { bench.frame_plain(N); });
        plain.push(p);
        for (std::size_t i = 0; i < variants.size(); ++i) {
            const Variant& v = variants[(i + std::size_t(r)) % variants.size()];
            const Timing t = timed([&] { bench.frame_accumulated(v, N); });
            accum[v.name].push(t);
            ratio_wall[v.name].push_back(t.wall_ms / p.wall_ms);
            ratio_cpu[v.name].push_back(t.cpu_ms / p.cpu_ms);
            if (v.path != gl::AccumPath::Legacy && bench.accumulator(v).batch() > 1)
                floor_ratio[v.name].push_back(timed([&] { bench.frame_kept(v, N); }).wall_ms /
                                              p.wall_ms);
        }
    }
    meas["plain_ms_median"] = median(plain.wall);
    meas["plain_cpu_ms_median"] = median(plain.cpu);
    meas["plain_ms_all"] = plain.wall;
    meas["plain_cpu_ms_all"] = plain.cpu;
    double fastest_gl = 1e300;
    std::string fastest;
    for (const Variant& v : variants) {
        const Series& a = accum[v.name];
        const double wall = median(ratio_wall[v.name]), cpu = median(ratio_cpu[v.name]);
        meas["accum_ms_median"][v.name] = median(a.wall);
        meas["accum_cpu_ms_median"][v.name] = median(a.cpu);
        meas["accum_ms_all"][v.name] = a.wall;
        meas["accum_cpu_ms_all"][v.name] = a.cpu;
        meas["ratio_wall_median"][v.name] = wall;
        meas["ratio_cpu_median"][v.name] = cpu;
        meas["ratio_wall_best"][v.name] = best(a.wall) / best(plain.wall);
        if (median(a.wall) < fastest_gl) fastest_gl = median(a.wall), fastest = v.name;
        std::string floor;
        if (!floor_ratio[v.name].empty()) {
            meas["kept_ratio_wall_median"][v.name] = median(floor_ratio[v.name]);
            floor = fmt("; floor (the passes kept in the %d layers, nothing added) %.3f x",
                        bench.accumulator(v).batch(), median(floor_ratio[v.name]));
        }
        targets.push_back(
            {"a." + v.name, fmt("%d passes with accumulation / without (%s)", N, v.name.c_str()),
             wall, 1.25, "<=", "x",
             fmt("median of %d paired ratios; CPU %.3f x; medians %.1f vs %.1f ms wall, %.1f vs "
                 "%.1f ms CPU; best %.3f x%s",
                 o.repeat, cpu, median(a.wall), median(plain.wall), median(a.cpu),
                 median(plain.cpu), best(a.wall) / best(plain.wall), floor.c_str())});
    }
    // The GL 3.0 path against the imageLoad one, paired within each repeat: frame time
    // fbo-blend / fbo, and the accumulation's own cost, (t - plain) / (t_fbo - plain).
    if (accum.count("fbo") && accum.count("fbo-blend")) {
        std::vector<double> frame, overhead;
        for (int r = 0; r < o.repeat; ++r) {
            const double blend = accum["fbo-blend"].wall[std::size_t(r)];
            const double image = accum["fbo"].wall[std::size_t(r)];
            const double p = plain.wall[std::size_t(r)];
            frame.push_back(blend / image);
            overhead.push_back((blend - p) / (image - p));
        }
        meas["blend_vs_fbo"] = {{"frame_ratio_median", median(frame)},
                                {"overhead_ratio_median", median(overhead)},
                                {"frame_ratios", frame},
                                {"overhead_ratios", overhead},
                                {"passes", N}};
    }

    return {fastest, fastest_gl};
}

void measure_bandwidth(const Options& o, const Scene& scene, GlBench& bench,
                       const std::vector<Variant>& variants, nlohmann::json& meas,
                       std::vector<Target>& targets) {
    const int N = o.passes;
    // (b) the accumulate step alone against memcpy, interleaved per repeat.
    // Wall bandwidth is the target's measure; per CPU-second bandwidth is reported beside it:
    // memcpy runs on one thread (its CPU time is its wall time), the accumulate step on
    // llvmpipe's threads, and CPU time does not count the time neighbours took the cores.
    MemcpyBench copier;
    std::vector<double> memcpy_bps, memcpy_cpu_bps;
    std::map<std::string, std::vector<double>> step_ms, step_bps, step_cpu_bps;
    const double pixels = double(scene.width) * scene.height;
    for (const Variant& v : variants) {
        bench.frame_kept(v, bench.accumulator(v).batch()); // real passes in every layer
        bench.accumulate_only(v, N);                       // warm-up
    }
    for (int r = 0; r < o.repeat; ++r) {
        const double c0 = process_cpu_ms();
        memcpy_bps.push_back(copier.bytes_per_second());
        memcpy_cpu_bps.push_back(copier.bytes() / ((process_cpu_ms() - c0) / 1000.0));
        for (const Variant& v : variants) {
            const Timing t = timed([&] { bench.accumulate_only(v, N); });
            const double bytes = pixels * accum_frame_bytes_per_pixel(bench.accumulator(v), N);
            step_ms[v.name].push_back(t.wall_ms / N);
            step_bps[v.name].push_back(bytes / (t.wall_ms / 1000.0));
            step_cpu_bps[v.name].push_back(bytes / (t.cpu_ms / 1000.0));
        }
    }
    const double copy_bps = median(memcpy_bps), copy_cpu_bps = median(memcpy_cpu_bps);
    meas["memcpy_bytes_per_s_median"] = copy_bps;
    meas["memcpy_bytes_per_cpu_s_median"] = copy_cpu_bps;
    meas["memcpy_bytes_per_s_best"] = *std::max_element(memcpy_bps.begin(), memcpy_bps.end());
    for (const Variant& v : variants) {
        const double bps = median(step_bps[v.name]);
        const double bytes = accum_frame_bytes_per_pixel(bench.accumulator(v), N) / N;
        meas["accum_step_ms_median"][v.name] = median(step_ms[v.name]);
        const double cpu_bps = median(step_cpu_bps[v.name]);
        meas["accum_bytes_per_s_median"][v.name] = bps;
        meas["accum_bytes_per_cpu_s_median"][v.name] = cpu_bps;
        meas["accum_bytes_per_pixel_per_pass"][v.name] = bytes;
        targets.push_back(
            {"b." + v.name, fmt("accumulate step bandwidth / memcpy (%s)", v.name.c_str()),
             bps / copy_bps, 0.5, ">=", "x",
             fmt("%.2f GB/s (%.2f B/pixel/pass, %.3f ms/pass) vs memcpy %.2f GB/s (medians of "
                 "%d); per CPU-second %.2f vs %.2f GB/s = %.3f x",
                 bps / 1e9, bytes, median(step_ms[v.name]), copy_bps / 1e9, o.repeat, cpu_bps / 1e9,
                 copy_cpu_bps / 1e9, cpu_bps / copy_cpu_bps)});
    }
}

// (c)'s targets, against the fastest GL variant of (a).
void add_reference_targets(const Options& o, const ReferenceTimes& rt,
                           const std::pair<std::string, double>& fastest_variant,
                           std::vector<Target>& targets) {
    const int N = o.passes;
    const auto& [fastest, fastest_gl] = fastest_variant;
    const auto& [ex1, ex2, ex_all, speedup, cores, cpus] = rt;
    targets.push_back({"c.time", fmt("exact reference / fastest %d-pass GL accumulation", N),
                       ex_all / fastest_gl, 1.0, "<=", "x",
                       fmt("%.1f ms on %d threads vs %.2f ms (%s, median)", ex_all, cores,
                           fastest_gl, fastest.c_str())});
    targets.push_back(
        {"c.scaling", "exact reference speed-up, 1 -> 2 threads", speedup, 1.8, ">=", "x",
         fmt("median of %d repeats (1 thread pinned to each CPU, then 2); best %.1f "
             "ms -> %.1f ms%s",
             o.ref_repeat, ex1, ex2, cpus < 2 ? " (only 1 CPU: no speed-up possible)" : "")});
}

void print_report(const std::vector<Target>& targets,
                  const std::map<std::string, std::string>& unavailable,
                  const nlohmann::json& meas) {
    std::printf("%-56s %10s %8s  %s\n", "target", "measured", "goal", "result");
    for (const Target& t : targets)
        std::printf("%-56s %8.3f %-2s %2s %5.2f  %s   %s\n", t.name.c_str(), t.measured,
                    t.unit.c_str(), t.compare.c_str(), t.target, t.pass() ? "pass" : "FAIL",
                    t.detail.c_str());
    for (const auto& [name, why] : unavailable)
        std::printf("(%s not measured: %s)\n", name.c_str(), why.c_str());
    if (meas.contains("blend_vs_fbo")) {
        const nlohmann::json& b = meas["blend_vs_fbo"];
        std::printf("(GL 3.0 path / imageLoad path, %d passes, medians of paired ratios: frame "
                    "time fbo-blend / fbo %.3f x; accumulation cost (frame - plain) %.3f x; add "
                    "step alone %.3f vs %.3f ms per pass)\n",
                    b["passes"].get<int>(), b["frame_ratio_median"].get<double>(),
                    b["overhead_ratio_median"].get<double>(),
                    meas["accum_step_ms_median"].value("fbo-blend", 0.0),
                    meas["accum_step_ms_median"].value("fbo", 0.0));
    }
    std::printf("(load average %s at the start, %s at the end)\n",
                meas["load_average_start"].get<std::string>().c_str(),
                meas["load_average_end"].get<std::string>().c_str());
}

void write_json(const Options& o, const Scene& scene, GlBench& bench,
                const std::map<std::string, std::string>& unavailable, const nlohmann::json& meas,
                const std::vector<Target>& targets) {
    const int N = o.passes;
    nlohmann::json j;
    j["program"] = "perf_targets";
    j["backend"] = gl::to_string(bench.context().backend());
    j["renderer"] = bench.context().renderer();
    j["device"] = bench.context().device_name();
    j["scene"] = scene.name;
    j["width"] = scene.width;
    j["height"] = scene.height;
    j["triangles"] = int(scene.primitives.size());
    j["passes"] = N;
    j["memory_passes"] = o.memory_passes;
    j["repeat"] = o.repeat;
    j["unavailable"] = unavailable;
    j["measurements"] = meas;
    j["targets"] = nlohmann::json::array();
    for (const Target& t : targets)
        j["targets"].push_back(to_json(t));
    write_text_atomically(o.json_out, j.dump(2) + "\n");
}

// (f) multisampling: three frames of the benchmark scene, each multisample::Technique::frame()
// (drawn, resolved, read back), timed in an order rotated per repeat; the ratios are taken
// within each repeat (paired). The aliased frame is the same technique with samples = 1: the
// same draw, a copying blit and the same RGBA8 read-back, so the ratio is multisampling's cost
// alone. The technique offers no frame without its read-back, so every frame includes one
// (the shader resolve's RGBA32F target reads back 16 bytes a pixel against the blit's 4).
void measure_multisample(const Options& o, const Scene& scene, GlBench& bench, nlohmann::json& meas,
                         std::vector<Target>& targets) {
    gl::Context& ctx = bench.context();
    const int n = std::min(4, gl::max_samples(ctx));
    if (n < 2) {
        meas["multisample_unavailable"] = fmt("GL_MAX_SAMPLES is %d", gl::max_samples(ctx));
        return;
    }
    auto settings = [](int samples, const char* resolve) {
        multisample::Settings s; // (assigned, not designated: some members have no initialiser)
        s.samples = samples;
        s.resolve = resolve;
        return s;
    };
    multisample::Technique aliased(ctx, scene, settings(1, "blit"));
    multisample::Technique blit(ctx, scene, settings(n, "blit"));
    multisample::Technique box(ctx, scene, settings(n, "box"));
    const std::vector<std::function<void()>> frames = {
        [&] { aliased.frame(); }, [&] { blit.frame(); }, [&] { box.frame(); }};
    for (const auto& f : frames) // warm-up: first touch of each target, shader compiles
        f();
    ctx.check();
    std::vector<Series> ms(frames.size());
    std::vector<double> msaa_ratio, resolve_ratio;
    for (int r = 0; r < o.repeat; ++r) {
        std::vector<Timing> t(frames.size());
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const std::size_t k = (i + std::size_t(r)) % frames.size();
            t[k] = timed(frames[k]);
            ms[k].push(t[k]);
        }
        msaa_ratio.push_back(t[1].wall_ms / t[0].wall_ms);
        resolve_ratio.push_back(t[2].wall_ms / t[1].wall_ms);
    }
    ctx.check();
    const char* names[] = {"aliased", "msaa_blit", "msaa_shader_box"};
    for (std::size_t k = 0; k < frames.size(); ++k)
        meas["multisample_ms_median"][names[k]] = median(ms[k].wall);
    meas["multisample_samples"] = n;
    targets.push_back({"f.msaa", fmt("%dx MSAA frame with blit resolve / one aliased frame", n),
                       median(msaa_ratio), 2.5, "<=", "x",
                       fmt("median of %d paired ratios; medians %.2f vs %.2f ms wall; each "
                           "frame read back",
                           o.repeat, median(ms[1].wall), median(ms[0].wall))});
    targets.push_back({"f.resolve", fmt("%dx MSAA frame, box shader resolve / blit resolve", n),
                       median(resolve_ratio), 1.2, "<=", "x",
                       fmt("median of %d paired ratios; medians %.2f vs %.2f ms wall; each "
                           "frame read back (RGBA32F vs RGBA8)",
                           o.repeat, median(ms[2].wall), median(ms[1].wall))});
}

// (e): the heavy-static scene, built here (seeded, as random2000).
Scene motion_benchmark_scene() {
    Scene s = random_triangles_scene(512, 512, 8000, 2000, 40.0);
    s.name = "motion-heavy-static";
    s.depth_test = true;
    const glm::dvec3 hub{256, 256, 0.5}; // z 0.5: in front of the static triangles at z 0
    for (int k = 0; k < 8; ++k) {
        const double a = k * 0.785398163397448, h = 0.06;
        Primitive spoke;
        spoke.vertices = {hub, hub + 120.0 * glm::dvec3(std::cos(a - h), std::sin(a - h), 0),
                          hub + 120.0 * glm::dvec3(std::cos(a + h), std::sin(a + h), 0)};
        spoke.color = {1, 0.9, 0.3, 1};
        spoke.motion_rotate = {hub, {0, 0, 1}, 30};
        s.primitives.push_back(spoke);
    }
    return s;
}

void measure_motion_blur(const Options& o, nlohmann::json& meas, std::vector<Target>& targets) {
    const Scene scene = motion_benchmark_scene();
    gl::ContextConfig config;
    config.backend = gl::parse_backend(o.backend);
    config.width = scene.width;
    config.height = scene.height;
    config.device = o.device;
    auto ctx = gl::create_context(config);
    gl::Accumulator accum(*ctx, gl::AccumPath::FloatFbo, scene.width, scene.height);
    // motion_blur's time loop into one accumulator (its TimeLoop, as its Technique::frame runs
    // it), each frame ended by accum.flush() instead of the read-back.
    using motion_blur::StaticOpt;
    std::map<StaticOpt, std::unique_ptr<motion_blur::TimeLoop>> blur;
    for (StaticOpt opt : {StaticOpt::None, StaticOpt::Accum, StaticOpt::Restore})
        blur[opt] = std::make_unique<motion_blur::TimeLoop>(*ctx, scene, opt, accum);
    for (int n : {8, 32}) {
        const std::vector<WeightedSample> samples = motion_blur::box_time_samples(n);
        auto frame = [&](StaticOpt opt) {
            return timed([&] {
                blur[opt]->accumulate(samples);
                accum.flush();
                ctx->gl().Finish();
            });
        };
        for (auto& [opt, b] : blur)
            frame(opt); // warm-up: shader compiles, first touch of the targets
        // Paired: each repeat times the three frames back to back, so slow drift cancels.
        std::map<StaticOpt, std::vector<double>> ms, ratio;
        for (int r = 0; r < o.repeat; ++r) {
            const double full = frame(StaticOpt::None).wall_ms;
            ms[StaticOpt::None].push_back(full);
            for (StaticOpt opt : {StaticOpt::Accum, StaticOpt::Restore}) {
                const double t = frame(opt).wall_ms;
                ms[opt].push_back(t);
                ratio[opt].push_back(t / full);
            }
        }
        for (auto& [opt, v] : ms)
            meas["motion_blur_ms"][motion_blur::to_string(opt)][std::to_string(n)] = median(v);
        for (StaticOpt opt : {StaticOpt::Accum, StaticOpt::Restore}) {
            const std::string name = motion_blur::to_string(opt);
            targets.push_back(
                {fmt("e.%s.n%d", name.c_str(), n),
                 fmt("motion blur %s / full re-render, N = %d", name.c_str(), n),
                 median(ratio[opt]), 0.5, "<=", "x",
                 fmt("%.2f ms vs %.2f ms (medians of %d; %d static triangles, 8 moving, %dx%d, "
                     "fbo)",
                     median(ms[opt]), median(ms[StaticOpt::None]), o.repeat,
                     int(scene.primitives.size()) - 8, scene.width, scene.height)});
        }
    }
}

// One untimed warm-up of each frame (shader compiles, uploads, first touch), then --repeat
// rounds that time every frame once in turn, so that a ratio pairs adjacent runs: ms[k][r].
std::vector<std::vector<double>> round_robin_ms(const Options& o,
                                                std::span<const std::function<void()>> frames) {
    for (const auto& f : frames)
        f();
    std::vector<std::vector<double>> ms(frames.size());
    for (int r = 0; r < o.repeat; ++r)
        for (std::size_t k = 0; k < frames.size(); ++k)
            ms[k].push_back(timed(frames[k]).wall_ms);
    return ms;
}

// The median over the rounds of ms[a][r] / ms[b][r].
double paired_ratio(const std::vector<std::vector<double>>& ms, int a, int b) {
    std::vector<double> r;
    for (std::size_t k = 0; k < ms[a].size(); ++k)
        r.push_back(ms[a][k] / ms[b][k]);
    return median(r);
}

// A context of size x size pixels on --backend / --device.
std::unique_ptr<gl::Context> square_context(const Options& o, int size) {
    gl::ContextConfig config;
    config.backend = gl::parse_backend(o.backend);
    config.width = config.height = size;
    config.device = o.device;
    return gl::create_context(config);
}

// ---- (g) smooth lines ----------------------------------------------------------------------
// On 10,000 seeded random lines (1024^2 in pixel units, widths 1-3 px, lengths 4-64 px), one
// frame of each, read back (the techniques' frame() ends with the read-back, so every frame
// here does), glFinish inside the clock:
//   aliased  the driver technique's parts: its target cleared, its GL_LINES drawn with no
//            smoothing and no blending, read back (a variant the technique does not offer)
//   smooth   smooth_lines::Technique::frame(), coverage "driver": GL_LINE_SMOOTH, SRC_ALPHA /
//            ONE_MINUS_SRC_ALPHA, depth test on, depth mask off
//   shader   the same with coverage "shader": the exact-coverage shader, the same blend state
//   accum16  accum_jitter::Technique::frame(): 16 (--passes) rooks passes of the lines as
//            rectangles, accumulated in the float path and returned (glAccum(GL_RETURN))
// Each ratio is the median of ratios of adjacent runs (paired, as (a)). Goals, chosen: a
// smooth line may cost twice an aliased one (one alpha and a blend per fragment, a footprint
// one pixel wider); one smoothed pass must cost under a quarter of 16 passes; the shader path
// may cost twice the driver's (a geometry stage and an exact area per fragment).
Scene smooth_lines_scene(int size, int lines) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, size), len(4, 64), ang(0, 2 * 3.14159265358979),
        wid(1, 3), col(0.2, 1);
    Scene s;
    s.name = "random_lines";
    s.width = s.height = size;
    s.projection = {Projection::Kind::Ortho, 0, double(size), 0, double(size), -1, 1};
    for (int k = 0; k < lines; ++k) {
        const glm::dvec3 a(u(rng), u(rng), 0);
        const double l = len(rng), t = ang(rng);
        Primitive p;
        p.type = PrimitiveType::Line;
        p.vertices = {a, a + glm::dvec3(l * std::cos(t), l * std::sin(t), 0)};
        p.width = wid(rng);
        p.color = {col(rng), col(rng), col(rng), 1};
        s.primitives.push_back(p);
    }
    return s;
}

void measure_smooth_lines(const Options& o, nlohmann::json& meas, std::vector<Target>& targets) {
    // 10,000 lines at the default --size 1024 (the goal's >= 10,000); as many per pixel at
    // other sizes (the report's quick run: 256^2, 625 lines). --passes for the accumulation.
    const int kSize = o.size, kPasses = o.passes;
    const int kLines = std::max(500, int(10000.0 * kSize * kSize / (1024.0 * 1024.0)));
    const Scene scene = smooth_lines_scene(kSize, kLines);
    const auto ctx = square_context(o, kSize);
    const auto strokes = smooth_lines::window_strokes(scene);
    smooth_lines::Technique driver(*ctx, scene, {.coverage = "driver"}, strokes);
    smooth_lines::Technique shader(*ctx, scene, {.coverage = "shader"}, strokes);
    accum_jitter::Technique accum(
        *ctx, scene, {.samples = kPasses, .pattern = "rooks", .accum = gl::AccumPath::FloatFbo});
    const std::function<void()> frames[] = {
        [&] {
            driver.target().bind();
            driver.opaque().clear(); // the background, depth 1
            driver.draw_strokes();   // GL_LINES, no state set: no smoothing, no blending
            driver.target().read_rgba();
            ctx->check();
        },
        [&] { driver.frame(); }, [&] { shader.frame(); }, [&] { accum.frame(); }};
    const char* names[] = {"aliased", "smooth", "shader", "accum16"};
    const auto ms = round_robin_ms(o, frames);
    for (int k = 0; k < 4; ++k)
        meas["smooth_lines_ms_median"][names[k]] = median(ms[k]);
    const std::string what =
        fmt("%d lines, 1-3 px, %dx%d; medians %.1f aliased, %.1f smooth, "
            "%.1f shader, %.1f accum16 ms; each frame read back",
            kLines, kSize, kSize, median(ms[0]), median(ms[1]), median(ms[2]), median(ms[3]));
    targets.push_back({"g.smooth_vs_aliased", "smooth lines / the same lines aliased (driver)",
                       paired_ratio(ms, 1, 0), 2.0, "<=", "x", what});
    targets.push_back({"g.smooth_vs_accum16",
                       fmt("smooth lines / %d-pass accumulation of them", kPasses),
                       paired_ratio(ms, 1, 3), 0.25, "<=", "x", what});
    targets.push_back({"g.shader_vs_driver", "exact-coverage shader / driver smooth lines",
                       paired_ratio(ms, 2, 1), 2.0, "<=", "x", what});
}

// ---- (i) texture brushes --------------------------------------------------------------------
// 10,000 lines (smooth_lines_scene: widths 1-3 px) and 10,000 seeded random points (1-8 px) at
// --size 1024 (as many per pixel at other sizes), one frame each of a technique's frame()
// (each over the background into its single-sampled RGBA8 + depth target, SRC_ALPHA /
// ONE_MINUS_SRC_ALPHA, depth test on and depth mask off, read back):
//   brush    texture_brush::Technique: textured quads, the 16-texel disc brush, trilinear, the
//            shader pipeline
//   fixed    the same with the fixed-function pipeline: glTexEnv(GL_MODULATE), client arrays
//   driver   smooth_lines::Technique, coverage "driver": GL_LINES / GL_POINTS with
//            GL_LINE_SMOOTH / GL_POINT_SMOOTH
//   shader   smooth_lines::Technique, coverage "shader": the exact-coverage shader
// Ratios are medians of paired ratios. Goals, chosen: a brush quad has three times the fill
// of the primitive (the brush's margin and the reach beyond it) but no per-fragment geometry:
// at most twice the driver's smoothing and no slower than the exact-coverage shader; the
// fixed-function path within 20% of the shader path (the same vertices and texture).
Scene brush_points_scene(int size, int points) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(0, size), sz(1, 8), col(0.2, 1);
    Scene s;
    s.name = "random_points";
    s.width = s.height = size;
    s.projection = {Projection::Kind::Ortho, 0, double(size), 0, double(size), -1, 1};
    for (int k = 0; k < points; ++k) {
        Primitive p;
        p.type = PrimitiveType::Point;
        p.vertices = {{u(rng), u(rng), 0}};
        p.size = sz(rng);
        p.color = {col(rng), col(rng), col(rng), 1};
        s.primitives.push_back(p);
    }
    return s;
}

void measure_texture_brush(const Options& o, nlohmann::json& meas, std::vector<Target>& targets) {
    const int kSize = o.size;
    const int kCount = std::max(500, int(10000.0 * kSize * kSize / (1024.0 * 1024.0)));
    const auto ctx = square_context(o, kSize);
    for (const bool lines : {true, false}) {
        const Scene scene =
            lines ? smooth_lines_scene(kSize, kCount) : brush_points_scene(kSize, kCount);
        texture_brush::Technique brush(*ctx, scene, {.brush_size = 16});
        texture_brush::Technique fixed(*ctx, scene,
                                       {.brush_size = 16, .pipeline = gl::BrushPipeline::Fixed});
        const auto strokes = smooth_lines::window_strokes(scene);
        smooth_lines::Technique driver(*ctx, scene, {.coverage = "driver"}, strokes);
        smooth_lines::Technique shaded(*ctx, scene, {.coverage = "shader"}, strokes);
        const std::function<void()> frames[] = {[&] { brush.frame(); }, [&] { fixed.frame(); },
                                                [&] { driver.frame(); }, [&] { shaded.frame(); }};
        const char* names[] = {"brush", "fixed", "driver", "shader"};
        const auto ms = round_robin_ms(o, frames);
        const char* kind = lines ? "lines" : "points";
        for (int k = 0; k < 4; ++k)
            meas["texture_brush_ms_median"][kind][names[k]] = median(ms[k]);
        const std::string what =
            fmt("%d %s (%s), %dx%d; medians %.1f brush, %.1f fixed, %.1f driver smooth, %.1f "
                "exact-coverage shader ms; each frame read back",
                kCount, kind, lines ? "1-3 px" : "1-8 px", kSize, kSize, median(ms[0]),
                median(ms[1]), median(ms[2]), median(ms[3]));
        const std::string id = lines ? "i.lines" : "i.points";
        targets.push_back({id + "_vs_driver", fmt("brush %s / driver smooth %s", kind, kind),
                           paired_ratio(ms, 0, 2), 2.0, "<=", "x", what});
        targets.push_back({id + "_vs_shader",
                           fmt("brush %s / exact-coverage shader %s", kind, kind),
                           paired_ratio(ms, 0, 3), 1.0, "<=", "x", what});
        targets.push_back({id + "_fixed_vs_shader",
                           fmt("brush %s: fixed-function / shader pipeline", kind),
                           paired_ratio(ms, 1, 0), 1.2, "<=", "x", what});
    }
}

// (h) polygon_smooth's shader path, polygon_smooth::Technique::frame() with coverage Shader
// (exact coverage, SRC_ALPHA_SATURATE front to back, the background last, read back) / one
// aliased pass of the same scene into an RGBA8 target of the same kind, read back too (the
// technique's frame() ends with its read-back): the median of the ratios of adjacent runs, as
// (a). Both scenes are painter's scenes (no depth test), whose front-to-back order, the one
// the technique's sort_primitives finds, is the file order reversed. On the benchmark scene, whose triangles overlap, and
// on a mesh of about as many triangles that share edges and never overlap (a jittered grid of
// 32 x 32 cells at the same size, two triangles each, every triangle its own colour).
Scene mesh_scene(int size) {
    Scene s;
    s.name = "mesh";
    s.width = s.height = size;
    s.background = {0.05, 0.05, 0.05, 1.0};
    s.projection = {Projection::Kind::Ortho, 0.0, double(size), 0.0, double(size), -1, 1};
    const int cells = 32;
    const double lo = 0.05 * size + 0.37, step = (0.9 * size - 0.58) / cells;
    std::uint64_t state = 13;
    auto uniform = [&] { // splitmix64
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    };
    std::vector<glm::dvec3> v;
    for (int j = 0; j <= cells; ++j)
        for (int i = 0; i <= cells; ++i) {
            const bool inner = i > 0 && i < cells && j > 0 && j < cells;
            v.push_back({lo + step * (i + (inner ? 0.6 * uniform() - 0.3 : 0.0)),
                         lo + step * (j + (inner ? 0.6 * uniform() - 0.3 : 0.0)), 0.0});
        }
    auto at = [&](int i, int j) { return v[std::size_t(j * (cells + 1) + i)]; };
    for (int j = 0; j < cells; ++j)
        for (int i = 0; i < cells; ++i)
            for (const auto& [b, c] : {std::pair{at(i + 1, j), at(i + 1, j + 1)},
                                       std::pair{at(i + 1, j + 1), at(i, j + 1)}}) {
                Primitive p;
                p.vertices = {at(i, j), b, c};
                p.color = {0.2 + 0.8 * uniform(), 0.2 + 0.8 * uniform(), 0.2 + 0.8 * uniform(),
                           1.0};
                s.primitives.push_back(p);
            }
    return s;
}

void measure_polygon_smooth(const Options& o, const Scene& benchmark, GlBench& bench,
                            nlohmann::json& meas, std::vector<Target>& targets) {
    gl::Context& ctx = bench.context();
    for (const Scene& scene : {benchmark, mesh_scene(benchmark.width)}) {
        polygon_smooth::Technique smooth(ctx, scene,
                                         {.coverage = polygon_smooth::Coverage::Shader});
        gl::Framebuffer target(ctx, {.width = scene.width,
                                     .height = scene.height,
                                     .color = gl::ColorFormat::RGBA8,
                                     .depth = false});
        gl::SceneRenderer aliased(ctx, scene);
        auto aliased_frame = [&] {
            target.bind();
            aliased.clear(scene);
            aliased.draw();
            target.read_rgba();
        };
        auto smooth_frame = [&] { smooth.frame(); };
        aliased_frame(), smooth_frame(); // warm-up: shader compiles, first touches
        std::vector<double> ratios, aliased_ms, smooth_ms;
        for (int r = 0; r < o.repeat; ++r) {
            const double a = timed(aliased_frame).wall_ms, b = timed(smooth_frame).wall_ms;
            aliased_ms.push_back(a), smooth_ms.push_back(b), ratios.push_back(b / a);
        }
        ctx.check();
        const std::string id = scene.name == "mesh" ? "mesh" : "random";
        meas["polygon_smooth"][id] = {
            {"aliased_ms", aliased_ms}, {"shader_ms", smooth_ms}, {"ratios", ratios}};
        targets.push_back(
            {"h." + id,
             fmt("polygon_smooth shader path / one aliased pass (%s)", scene.name.c_str()),
             median(ratios), 2.0, "<=", "x",
             fmt("%dx%d, %d triangles: median %.1f ms vs %.1f ms (paired, %d repeats); both "
                 "frames read back",
                 scene.width, scene.height, int(scene.primitives.size()), median(smooth_ms),
                 median(aliased_ms), o.repeat)});
    }
}

int run(const Options& o) {
    retain_freed_memory(); // else the plain frames' cost depends on what ran first (memory.h)
    if (!o.json_out.empty()) check_writable(o.json_out);
    const Scene scene = benchmark_scene(o);
    nlohmann::json meas;
    std::vector<Target> targets;
    meas["load_average_start"] = load_average();
    // (c)'s timings first, before llvmpipe starts its threads.
    const ReferenceTimes rt = measure_reference(o, scene, meas);

    GlBench bench(o, scene);
    std::map<std::string, std::string> unavailable;
    const std::vector<Variant> variants = bench.available(wanted_variants(o), unavailable);
    if (variants.empty()) throw Unavailable("no accumulation path on " + o.backend);
    std::fprintf(stderr, "perf_targets: %s (%s), %dx%d, %d triangles, %d passes, load %s\n",
                 o.backend.c_str(), bench.context().renderer().c_str(), scene.width, scene.height,
                 int(scene.primitives.size()), o.passes, load_average().c_str());
    describe_variants(bench, variants, meas);
    measure_memory(o, bench, variants, meas, targets);                        // (d)
    const auto fastest = measure_overhead(o, bench, variants, meas, targets); // (a)
    measure_bandwidth(o, scene, bench, variants, meas, targets);              // (b)
    add_reference_targets(o, rt, fastest, targets);                           // (c)
    measure_motion_blur(o, meas, targets);                                    // (e)
    measure_multisample(o, scene, bench, meas, targets);                      // (f)
    measure_smooth_lines(o, meas, targets);                                   // (g)
    measure_polygon_smooth(o, scene, bench, meas, targets);                   // (h)
    measure_texture_brush(o, meas, targets);                                  // (i)
    meas["load_average_end"] = load_average();
    print_report(targets, unavailable, meas);
    if (!o.json_out.empty()) write_json(o, scene, bench, unavailable, meas, targets);
    return kExitOk;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app("Measures the suite's performance targets as ratios (see the source's header)",
                 "perf_targets");
    Options o;
    app.add_option("--backend", o.backend, "GL backend: osmesa or egl")
        ->check(CLI::IsMember({"osmesa", "egl"}));
    app.add_option("--device", o.device, "EGL device: index or name substring");
    app.add_option("--json", o.json_out, "write the results as JSON here");
    app.add_option("--size", o.size, "window width and height")->check(aa::IntegerIn(16, 8192));
    app.add_option("--triangles", o.triangles, "random triangles")
        ->check(aa::IntegerIn(1, 1000000));
    app.add_option("--passes", o.passes, "passes N for (a)-(c)")->check(aa::IntegerIn(1, 1024));
    app.add_option("--memory-passes", o.memory_passes, "the large N of (d) (vs 16)")
        ->check(aa::IntegerIn(17, 4096));
    app.add_option("--repeat", o.repeat, "timed repeats per GL measurement (medians are used)")
        ->check(aa::IntegerIn(1, 100));
    app.add_flag("--sweep", o.sweep, "also measure other batch sizes");
    app.add_option("--ref-repeat", o.ref_repeat,
                   "paired timed repeats of the reference at 1 and 2 threads")
        ->check(aa::IntegerIn(1, 100));
    return tool_main(app, argc, argv, [&] { return run(o); });
}
