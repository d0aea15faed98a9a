// aa_caps: what this driver really does for antialiasing (measured by drawing), and optionally
// how fast the suite's GL paths run on it.
//
//   aa_caps --backend osmesa|egl [--device D] [--json] [--list-devices] [--bench]
#include "app/tool_main.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "core/timing.h"
#include "gl/accumulator.h"
#include "gl/caps.h"
#include "gl/context.h"
#include "gl/error.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "scene/builtin.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

namespace {

using Clock = std::chrono::steady_clock;

// Median of `runs` timings of `step` (glFinish inside), in milliseconds of wall time, and the
// median CPU time of the whole process (all llvmpipe threads): on a shared machine the wall
// time grows with other people's load, the CPU time much less.
double median_ms(aa::gl::Context& ctx, int runs, const std::function<void()>& step,
                 double* cpu_ms = nullptr) {
    std::vector<double> ms, cpu;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        const double c0 = aa::process_cpu_ms();
        step();
        ctx.gl().Finish();
        cpu.push_back(aa::process_cpu_ms() - c0);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    if (cpu_ms) *cpu_ms = aa::median(cpu);
    return aa::median(ms);
}

// Times one pass of the benchmark scene (random2000: 2000 triangles, 1024 x 1024) into the
// default framebuffer and a 4x MSAA FBO, and one accumulate step of each available path.
nlohmann::json bench(const aa::gl::ContextConfig& base) {
    using namespace aa::gl;
    const aa::Scene scene = aa::builtin_scene("random2000");
    ContextConfig cfg = base;
    cfg.width = scene.width, cfg.height = scene.height;
    cfg.accum_buffer = cfg.backend == Backend::OSMesa;
    auto ctx = create_context(cfg);
    SceneRenderer renderer(*ctx, scene);
    const int runs = 21;
    nlohmann::json j{{"scene", scene.name},
                     {"triangles", scene.primitives.size()},
                     {"size", {scene.width, scene.height}},
                     {"runs", runs},
                     {"statistic", "median ms, glFinish included"}};
    ctx->bind_default_framebuffer();
    renderer.clear(), renderer.draw(); // warm-up: shader compilation on first use
    double cpu = 0;
    j["pass_ms"] = median_ms(
        *ctx, runs, [&] { renderer.clear(), renderer.draw(); }, &cpu);
    j["pass_cpu_ms"] = cpu;
    {
        Framebuffer msaa(*ctx, {.width = scene.width,
                                .height = scene.height,
                                .samples = 4,
                                .color = ColorFormat::RGBA8,
                                .depth = true});
        msaa.bind();
        renderer.clear(), renderer.draw();
        j["pass_msaa_ms"] = median_ms(
            *ctx, runs, [&] { renderer.clear(), renderer.draw(); }, &cpu);
        j["pass_msaa_cpu_ms"] = cpu;
        j["msaa_samples"] = msaa.samples();
    }
    for (AccumPath path : {AccumPath::FloatFbo, AccumPath::Legacy}) {
        try {
            Accumulator acc(*ctx, path, scene.width, scene.height);
            acc.begin_pass();
            renderer.clear(), renderer.draw();
            acc.add(1.0 / 16);
            j["accumulate_ms"][to_string(path)] = median_ms(
                *ctx, runs, [&] { acc.add(1.0 / 16); }, &cpu);
            j["accumulate_cpu_ms"][to_string(path)] = cpu;
            j["result_ms"][to_string(path)] = median_ms(*ctx, 5, [&] { (void)acc.result(); });
        } catch (const aa::Unavailable& e) {
            j["accumulate_ms"][to_string(path)] = nullptr;
            j["unavailable"][to_string(path)] = e.what();
        }
    }
    return j;
}

void print_bench_text(const nlohmann::json& b) {
    std::printf("bench (%s, %d triangles, %dx%d, median of %d):\n",
                b["scene"].get<std::string>().c_str(), b["triangles"].get<int>(),
                b["size"][0].get<int>(), b["size"][1].get<int>(), b["runs"].get<int>());
    std::printf("  pass (clear + draw):      %.2f ms (process CPU %.2f ms)\n",
                b["pass_ms"].get<double>(), b["pass_cpu_ms"].get<double>());
    std::printf("  pass into %dx MSAA FBO:    %.2f ms (process CPU %.2f ms)\n",
                b["msaa_samples"].get<int>(), b["pass_msaa_ms"].get<double>(),
                b["pass_msaa_cpu_ms"].get<double>());
    for (const char* p : {"fbo", "legacy"}) {
        const auto& v = b["accumulate_ms"][p];
        if (v.is_null())
            std::printf("  accumulate step (%s): unavailable (%s)\n", p,
                        b["unavailable"][p].get<std::string>().c_str());
        else
            std::printf("  accumulate step (%s): %.2f ms (process CPU %.2f ms), result read-back "
                        "%.2f ms\n",
                        p, v.get<double>(), b["accumulate_cpu_ms"][p].get<double>(),
                        b["result_ms"][p].get<double>());
    }
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    CLI::App app{"aa_caps: measure what the GL driver really does for antialiasing", "aa_caps"};
    std::string backend = "egl", device;
    bool json = false, list = false, do_bench = false;
    app.add_option("--backend", backend, "osmesa or egl")->capture_default_str();
    app.add_option("--device", device,
                   "EGL device: index, name substring or 'surfaceless' (default: auto)");
    app.add_flag("--json", json, "print JSON instead of text");
    app.add_flag("--list-devices", list, "list the EGL devices and exit");
    app.add_flag("--bench", do_bench, "also time a 2000-triangle 1024x1024 pass and accumulate");
    return aa::tool_main(app, argc, argv, [&] {
        if (list) {
            nlohmann::json out = nlohmann::json::array();
            for (const auto& d : aa::gl::list_egl_devices()) {
                out.push_back({{"index", d.index},
                               {"name", d.name},
                               {"software", d.software},
                               {"extensions", d.extensions}});
                if (!json)
                    std::printf("%d: %s%s\n", d.index, d.name.c_str(),
                                d.software ? " (software)" : "");
            }
            if (json) std::cout << aa::json_text(out, 2) << "\n";
            return aa::kExitOk;
        }
        aa::gl::ContextConfig cfg;
        cfg.backend = aa::gl::parse_backend(backend);
        cfg.device = device;
        cfg.width = cfg.height = 64;
        cfg.accum_buffer = cfg.backend == aa::gl::Backend::OSMesa;
        nlohmann::json out;
        {
            auto ctx = aa::gl::create_context(cfg);
            const aa::gl::Caps caps = aa::gl::probe_caps(*ctx);
            out = aa::gl::to_json(caps);
            if (!json) std::cout << aa::gl::to_text(caps);
        }
        if (do_bench) {
            out["bench"] = bench(cfg);
            if (!json) print_bench_text(out["bench"]);
        }
        if (json) std::cout << aa::json_text(out, 2) << "\n";
        return aa::kExitOk;
    });
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
