// The book's accumulation buffer (section 10.2.2): render a pass, add weight * pass, repeat,
// then read the weighted sum. Two implementations behind one interface:
//
//  Legacy   glAccum on OSMesa's 16-bit accumulation buffer, exactly the book's API. Each pass
//           is rendered into the 8-bit default framebuffer. Mesa (src/mesa/main/accum.c) keeps
//           each channel as a signed 16-bit integer: GL_ACCUM adds trunc(c * (w * 32767)) with
//           c = v / 255 of the 8-bit pass, GL_RETURN writes round(clamp(acc / 32767) * 255).
//           So every pass loses up to 1/32767 by truncation (toward zero), and sums above 1.0
//           WRAP (acc > 32767 becomes negative and returns as 0), they do not saturate.
//  FloatFbo each pass is rendered into an RGBA8 target (quantised exactly like the book's
//           colour buffer) and added into an RGBA32F sum:
//               sum = fl(sum + fl(v * fl(w / 255)))   per pass, in pass order,
//           v the pass's 8-bit integer value. float32 rounding (relative 2^-24 per step) is the
//           only error; no clamp, no wrap. How the adds are scheduled (AccumOptions::batch):
//             batch 1  the pass target is one RGBA8 FBO; add() draws a full-screen pass that
//                      adds it into the sum with ONE/ONE blending (4 B read + 16 B read +
//                      16 B write per pixel and pass, plus a 16 B clear per frame).
//             batch K  K RGBA8 layers (textures) sharing one depth/stencil buffer; pass k goes
//                      into layer k mod K, add() only records the weight, and every K passes
//                      (and in flush()/result()) ONE full-screen pass reads the K layers and
//                      the old sum and writes the new sum into the other of two RGBA32F
//                      targets (ping-pong), at 4 + 32/K B per pass. The first batch after
//                      reset() writes the sum without reading one (so reset() clears nothing).
//                      Weights that differ within the batch: the terms are added one by one in
//                      pass order with `precise` arithmetic, bit-identical to batch 1. Equal
//                      weights (the box filter; AccumOptions::integer_sums): the batch's 8-bit
//                      values are summed as exact integers S and added as ONE term
//                      fl(S * fl(w / 255)): the exact batch sum rounded once, so within
//                      |S * w/255| * 2^-24 of one rounding of the exact sum, and never further
//                      from it than batch 1 by more than float rounding. Blend = true adds the
//                      batch's partial sum into ONE target with ONE/ONE blending instead: one
//                      rounding per batch differs (|error| <= K * 2^-24 * sum of |terms|).
//
// Memory is fixed at construction: nothing grows with the number of passes.
#pragma once

#include "image/image.h"

#include <memory>
#include <string>

namespace aa::gl {

class Context;
class Framebuffer;
class Program;

enum class AccumPath { Legacy, FloatFbo };
// "legacy" or "fbo" (case-insensitive); BadInput naming --accum otherwise.
AccumPath parse_accum_path(const std::string& name);
std::string to_string(AccumPath path);

// How the batched add reads the layers and the old sum. Both give the same bits: they read the
// same 8-bit integers and floats.
//   TexelFetch  texelFetch from sampler2D: GL 3.3, the GPU's native read path.
//   ImageLoad   imageLoad (GL 4.2): each RGBA8 layer read as one r32ui word and split into
//               its 4 bytes with shifts (an exact integer, no unorm conversion), the sum as
//               rgba32f. On llvmpipe it costs far less per layer than texelFetch, which goes
//               through the generic sampler: 1.0 against 2.0 ms per pass at K = 16 (below).
//   Auto        ImageLoad on llvmpipe when the context has it, TexelFetch elsewhere.
enum class AccumReader { Auto, TexelFetch, ImageLoad };

struct AccumOptions {
    // FloatFbo only: passes per full-screen add (see above). 0 = kDefaultAccumBatch, capped by
    // the fragment shader's texture or image units (GL_MAX_TEXTURE_IMAGE_UNITS - 1 or
    // GL_MAX_FRAGMENT_IMAGE_UNIFORMS - 1) and by 256 MiB of layers (at least 2); 1 = one add
    // per pass. Explicit values above the unit cap are lowered to it; batch() tells what was
    // used.
    int batch = 0;
    // FloatFbo with batch > 1: add each batch's partial sum with ONE/ONE blending instead of
    // the exact ping-pong (kept to compare the two by measurement: perf_targets).
    bool blend = false;
    AccumReader reader = AccumReader::Auto; // FloatFbo with batch > 1
    // FloatFbo with batch > 1: a batch whose weights are all equal is summed as integers (one
    // rounding per batch, see above). false = always term by term, bit-identical to batch 1.
    bool integer_sums = true;
};

// The default K, chosen by measurement on llvmpipe (perf_targets --sweep, 1024^2, 2000
// triangles, 16 passes; frame time with accumulation / without, medians of 5 paired runs):
// K = 1 2.85, 2 2.21, 4 1.86, 8 1.55, 16 1.63, 24 1.60, 31 1.55 (texelFetch at 16: 1.94).
// From K = 8 on the differences are within the run-to-run spread: 16 takes one add per frame
// of the book's largest table and keeps the layers at 64 MiB for 1024^2.
inline constexpr int kDefaultAccumBatch = 16;

class Accumulator {
  public:
    // Legacy needs an OSMesa context created with accum_buffer = true and of size w x h; on EGL
    // it throws aa::Unavailable("egl has no accumulation buffer: use --accum fbo").
    Accumulator(Context& ctx, AccumPath path, int width, int height, AccumOptions options = {});
    ~Accumulator();
    Accumulator(const Accumulator&) = delete;
    Accumulator& operator=(const Accumulator&) = delete;

    // Binds the 8-bit target the next pass is rendered into (and sets the viewport); the
    // caller clears it and draws.
    void begin_pass();
    // Adds weight * (the pass just rendered) to the sum. Weights may be negative. With a batch
    // K > 1 the add itself is deferred until K passes are waiting (or flush()/result()).
    void add(double weight);
    // Issues every deferred add to GL, so the GL sum holds all passes added so far (result()
    // calls it; timing code calls it to end a frame without reading it back). No-op for
    // Legacy and batch 1.
    void flush();
    // The sum. Legacy: glAccum(GL_RETURN, 1) into the colour buffer, read back as 8-bit values
    // (so the result is quantised and clamped to [0, 1]). FloatFbo: the float sums as they are.
    Image result();
    // Sets the sum to zero (done by the constructor).
    void reset();

    AccumPath path() const { return path_; }
    int width() const { return width_; }
    int height() const { return height_; }
    int passes() const { return passes_; }
    // Passes per full-screen add actually used: 1 for Legacy and unbatched FloatFbo.
    int batch() const;
    // Whether sums are added by ONE/ONE blending (unbatched FloatFbo, or AccumOptions::blend).
    bool blend() const;
    // The reader the batched add uses (never Auto); TexelFetch for Legacy and batch 1.
    AccumReader reader() const;

  private:
    struct Batched; // the K-layer machinery (accumulator.cpp)

    void add_unbatched(double weight);

    Context& ctx_;
    AccumPath path_;
    int width_, height_;
    int passes_ = 0;
    std::unique_ptr<Framebuffer> pass_, sum_; // FloatFbo, batch 1 only
    std::unique_ptr<Program> add_program_;    // FloatFbo, batch 1 only
    std::unique_ptr<Batched> batched_;        // FloatFbo, batch > 1 only
    unsigned empty_vao_ = 0;
};

} // namespace aa::gl
