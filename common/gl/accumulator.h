// The book's accumulation buffer (section 10.2.2): render a pass, add weight * pass, repeat,
// then read the weighted sum. Three paths behind one interface, and a ladder that picks one:
//   Legacy      glAccum on OSMesa's 16-bit accumulation buffer: the book's own API, with Mesa's
//               per-pass truncation and wrap-around above 1.0.
//   FloatFbo    each pass is rendered into one of K RGBA8 layers; every K passes one full-screen
//               pass adds them into an RGBA32F sum, reading layers and sum with imageLoad
//               (GL 4.2). Float rounding is its only error.
//   FloatBlend  the same K RGBA8 layers, read with texelFetch and added into one RGBA32F sum by
//               additive blending: GL 3.0 features only (float colour attachments, texelFetch,
//               unsigned integers), so it runs where imageLoad does not (softpipe's GL 3.3). It
//               performs the same float operations in the same order as FloatFbo: the same bits.
//   Auto        the ladder: Legacy where the context has an accumulation buffer of the target's
//               size, else FloatFbo where it has GL 4.2, else FloatBlend (every context of this
//               library has GL 3.3). path() tells which was taken.
// What each path rounds where, and the measurements that chose K and dropped other float
// variants, are in accumulator.md beside this file. Memory is fixed at construction.
#pragma once

#include "image/image.h"

#include <memory>
#include <string>
#include <vector>

namespace aa::gl {

class Context;

enum class AccumPath { Legacy, FloatFbo, FloatBlend, Auto };
// "legacy", "fbo", "fbo-blend" or "auto" (case-insensitive); BadInput naming --accum otherwise.
AccumPath parse_accum_path(const std::string& name);
// The names parse_accum_path takes, in that order (for a flag's check and help).
const std::vector<std::string>& accum_path_names();
std::string to_string(AccumPath path);

// The path Auto takes on `ctx` for a w x h target (the ladder above; no GL object is made).
// A concrete path is returned as it is: the constructor says whether it can run.
AccumPath resolve_accum_path(Context& ctx, AccumPath path, int width, int height);

// The most the legacy path can lose to Mesa's truncation over `passes` passes, per channel:
// each GL_ACCUM truncates toward zero, losing under 1/32767 (accumulator.md). A prediction of
// the legacy path's image widens its tolerance by this much.
inline double legacy_truncation_bound(int passes) {
    return passes / 32767.0;
}

struct AccumOptions {
    // The float paths: passes per full-screen add, K. 0 = kDefaultAccumBatch, lowered so the
    // layers stay within 256 MiB (at least 2); any K is capped by what the add's shader can
    // read: FloatFbo's image units (one per layer plus one for the old sum), FloatBlend's
    // texture units (one per layer). batch() tells what was used.
    int batch = 0;
};

// The default K, chosen by measurement on llvmpipe (accumulator.md): from K = 8 on the
// differences were within the run-to-run spread, and 16 takes the book's largest table in one
// add per frame.
inline constexpr int kDefaultAccumBatch = 16;

class Accumulator {
  public:
    // Legacy needs an OSMesa context created with accum_buffer = true and of size w x h; on EGL
    // it throws aa::Unavailable("egl has no accumulation buffer: use --accum auto"). FloatFbo
    // needs GL 4.2 (imageLoad), else Unavailable; FloatBlend GL 3.0. Auto is resolved first
    // (resolve_accum_path).
    Accumulator(Context& ctx, AccumPath path, int width, int height, AccumOptions options = {});
    ~Accumulator();
    Accumulator(const Accumulator&) = delete;
    Accumulator& operator=(const Accumulator&) = delete;

    // Binds the 8-bit target the next pass is rendered into (and sets the viewport); the
    // caller clears it and draws.
    void begin_pass();
    // Adds weight * (the pass just rendered) to the sum. Weights may be negative. The float
    // paths defer the add until K passes wait (or flush()/result()).
    void add(double weight);
    // Issues every deferred add, so the GL sum holds all passes added so far (result() calls
    // it; timing code calls it to end a frame without reading back). No-op for Legacy.
    void flush();
    // The sum. Legacy: glAccum(GL_RETURN, 1) into the colour buffer, read back as 8-bit values
    // (so the result is quantised and clamped to [0, 1]). The float paths: the float sums as
    // they are.
    Image result();
    // Sets the sum to zero (done by the constructor).
    void reset();
    // Replaces the sum by weight * (the pass just rendered): glAccum(GL_LOAD, weight) on the
    // legacy path, reset() and add(weight) on the float ones (the same arithmetic; there only
    // for a pass begun with no other pass waiting, e.g. the frame's first: else logic_error).
    void load(double weight);

    AccumPath path() const { return path_; } // never Auto: the path taken
    int width() const { return width_; }
    int height() const { return height_; }
    int passes() const { return passes_; }
    // Passes per full-screen add actually used: 1 for Legacy.
    int batch() const;

  private:
    struct Layers; // the float path (accumulator.cpp)

    Context& ctx_;
    AccumPath path_;
    int width_, height_;
    int passes_ = 0;
    std::unique_ptr<Layers> layers_; // the float paths only
};

} // namespace aa::gl
