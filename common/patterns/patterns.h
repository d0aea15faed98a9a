// Subpixel sample patterns for supersampling (accumulation-buffer jitter, custom MSAA).
//
// Convention: a position p is pixel-relative in [0,1)^2 with y UP (GL window coordinates):
// for pixel (i, j) the point (i + p.x, j + p.y) is sampled. The pixel centre is (0.5, 0.5).
//
// Families (pattern_names() lists them, pattern_counts() their counts):
//   book       Table 10.1 of McReynolds & Blythe ch. 10, repaired (see tables.cpp).
//   jitterh    the OpenGL Programming Guide's jitter.h tables, shifted by +0.5.
//   d3d        the D3D / Vulkan standard multisample positions, flipped to y up.
//   grid       a regular rows x cols grid of cell centres (rows <= cols <= 2 rows).
//   jittered   one uniform random point per cell of the same rows x cols strata (seeded).
//   rooks      N-rooks / Latin hypercube: one point per column and per row of an N x N grid.
//   halton     Halton points, bases 2 and 3, indices 1..N (index 0 is the pixel corner).
//   r2         Roberts' R2 sequence, offset 0.5, so its first point is the pixel centre.
//   optimized  N-rooks sets on the 1/256 lattice found by simulated annealing on the
//              edge-coverage error (edge_measure.h); beats `book` at every count of it.
#pragma once

#include "patterns/filter.h"
#include "patterns/weighted_sample.h"

#include <cstdint>
#include <glm/vec2.hpp>
#include <string>
#include <vector>

namespace aa {

struct Pattern {
    std::string name;                  // the family, e.g. "book"
    std::vector<glm::dvec2> positions; // pixel-relative, in [0,1)^2, y up
};

// Makes the pattern `name` with `count` samples. `seed` only matters for the seeded families
// (jittered, rooks); the same (name, count, seed) gives bit-identical positions on every
// platform (the generator is our own, see rng.h). Throws BadInput with one line naming the
// family or count and listing what is supported.
Pattern make_pattern(const std::string& name, int count, std::uint64_t seed = 1);

// All family names, in a fixed order.
std::vector<std::string> pattern_names();

// The counts a family supports, ascending; empty means any count in 1..kMaxPatternCount.
// Throws BadInput for an unknown family.
std::vector<int> pattern_counts(const std::string& name);
// The counts of pattern_counts() as text for messages and help: "2, 3, 4", "any count 1..1024",
// or for grid its rule and first counts.
std::string pattern_count_list(const std::string& name);
// A program's --samples against --pattern's counts: throws BadInput naming both and the counts
// the family has.
void check_pattern_count(const std::string& name, int samples);

inline constexpr int kMaxPatternCount = 1024;

// True for families whose positions depend on the seed.
bool pattern_is_seeded(const std::string& name);

// Turns a pattern into accumulation passes for a reconstruction filter.
//  - box (radius 0.5): positions as given, every weight 1/N.
//  - wider filters (tent, gaussian): the pattern is stretched about the pixel centre over the
//    filter's support, p' = 0.5 + (p - 0.5) * 2 * radius, so the N points cover
//    [0.5 - r, 0.5 + r]^2; each pass is weighted by the filter at p' - centre and the weights
//    are renormalised to sum to 1 (a stratified quadrature of the filter integral).
// A point-symmetric pattern gets point-symmetric weights because the filters are even.
// Throws BadInput if the pattern is empty or every filter weight is zero.
std::vector<WeightedSample> weighted_samples(const Pattern& pattern, const Filter& filter);

} // namespace aa
