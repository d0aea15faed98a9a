// The book's accumulation buffer (section 10.2.2): render a pass, add weight * pass, repeat,
// then read the weighted sum. Two paths behind one interface:
//   Legacy    glAccum on OSMesa's 16-bit accumulation buffer: the book's own API, with Mesa's
//             per-pass truncation and wrap-around above 1.0.
//   FloatFbo  each pass is rendered into one of K RGBA8 layers; every K passes one full-screen
//             pass adds them into an RGBA32F sum. Float rounding is its only error.
// What each path rounds where, and the measurements that chose K and dropped other float
// variants, are in accumulator.md beside this file. Memory is fixed at construction.
#pragma once

#include "image/image.h"

#include <memory>
#include <string>

namespace aa::gl {

class Context;

enum class AccumPath { Legacy, FloatFbo };
// "legacy" or "fbo" (case-insensitive); BadInput naming --accum otherwise.
AccumPath parse_accum_path(const std::string& name);
std::string to_string(AccumPath path);

// The most the legacy path can lose to Mesa's truncation over `passes` passes, per channel:
// each GL_ACCUM truncates toward zero, losing under 1/32767 (accumulator.md). A prediction of
// the legacy path's image widens its tolerance by this much.
inline double legacy_truncation_bound(int passes) {
    return passes / 32767.0;
}

struct AccumOptions {
    // FloatFbo: passes per full-screen add, K. 0 = kDefaultAccumBatch, lowered so the layers
    // stay within 256 MiB (at least 2); any K is capped by the fragment shader's image units
    // (one per layer plus one for the old sum). batch() tells what was used.
    int batch = 0;
};

// The default K, chosen by measurement on llvmpipe (accumulator.md): from K = 8 on the
// differences were within the run-to-run spread, and 16 takes the book's largest table in one
// add per frame.
inline constexpr int kDefaultAccumBatch = 16;

class Accumulator {
  public:
    // Legacy needs an OSMesa context created with accum_buffer = true and of size w x h; on EGL
    // it throws aa::Unavailable("egl has no accumulation buffer: use --accum fbo"). FloatFbo
    // needs GL 4.2 (imageLoad), else Unavailable.
    Accumulator(Context& ctx, AccumPath path, int width, int height, AccumOptions options = {});
    ~Accumulator();
    Accumulator(const Accumulator&) = delete;
    Accumulator& operator=(const Accumulator&) = delete;

    // Binds the 8-bit target the next pass is rendered into (and sets the viewport); the
    // caller clears it and draws.
    void begin_pass();
    // Adds weight * (the pass just rendered) to the sum. Weights may be negative. FloatFbo
    // defers the add until K passes wait (or flush()/result()).
    void add(double weight);
    // Issues every deferred add, so the GL sum holds all passes added so far (result() calls
    // it; timing code calls it to end a frame without reading back). No-op for Legacy.
    void flush();
    // The sum. Legacy: glAccum(GL_RETURN, 1) into the colour buffer, read back as 8-bit values
    // (so the result is quantised and clamped to [0, 1]). FloatFbo: the float sums as they are.
    Image result();
    // Sets the sum to zero (done by the constructor).
    void reset();
    // Replaces the sum by weight * (the pass just rendered): glAccum(GL_LOAD, weight) on the
    // legacy path, reset() and add(weight) on the float one (the same arithmetic; there only
    // for a pass begun with no other pass waiting, e.g. the frame's first: else logic_error).
    void load(double weight);

    AccumPath path() const { return path_; }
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
    std::unique_ptr<Layers> layers_; // FloatFbo only
};

} // namespace aa::gl
