// Internal to aa_reference: the exact visible-area engine shared by render_exact and
// render_filtered.
//
// Two stages per row of pixels:
//  1. Classification (cheap, per row): each primitive's touched and fully covered pixels in the
//     row, from its cross-sections at the row's bottom and top. In painter's order the row is
//     swept from the topmost primitive down, skipping pixels a later primitive already covers
//     fully, so each pixel ends up with the primitives that can still be seen in it: the
//     partial ones above its topmost full cover, and that full cover (the "base").
//  2. Integration (exact, per pixel, only where needed): the slab sweep in coverage.cpp.
#pragma once

#include "core/huge_pages.h"
#include "reference/reference.h"
#include "reference/window_geometry.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace aa::ref::detail {

// Separable weights over a pixel for filtered integration: weight (ix, iy) at pixel-local (u, v)
// is filter.eval1(dx[ix] + u - 0.5) * filter.eval1(dy[iy] + v - 0.5): the filter of the output
// pixel (i - dx, j - dy) seen from pixel (i, j).
struct WeightSet {
    FilterProfile profile;
    std::vector<int> dx, dy;
    std::vector<double> kinks_u, kinks_v;    // where a profile has a kink, inside (0, 1)
    std::vector<double> nodes, node_weights; // Gauss-Legendre on [-1, 1]
    std::vector<double> full;                // each weight integrated over the whole pixel

    WeightSet(const Filter& f, std::vector<int> dx, std::vector<int> dy, int quadrature_points);
    int count() const { return int(dx.size() * dy.size()); }
    int index(int ix, int iy) const { return ix * int(dy.size()) + iy; }
};

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence).
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

// A boundary of some horizontal cross-section inside a pixel, in pixel-local coordinates:
// over ylo <= y <= yhi, x = at(y) is a straight line or a left/right arc of a circle.
struct Piece {
    enum class Curve : std::uint8_t { Line, ArcLeft, ArcRight };
    enum class Role : std::uint8_t {
        Opens,  // the owner's cross-section starts here (a left boundary)
        Closes, // ... and ends here (a right boundary)
        Split,  // no owner: a line where two depth planes are equal, or a filter kink
        Enter,  // the pixel's left side x = 0
        Leave   // the pixel's right side x = 1
    };
    Curve curve = Curve::Line;
    Role role = Role::Split;
    int owner = -1; // index into the pixel's primitive list
    double ylo = 0, yhi = 1;
    double xlo = 0, xhi = 0;          // x bounds over [ylo, yhi]
    double x0 = 0, y0 = 0, slope = 0; // line: x = x0 + slope * (y - y0)
    double cx = 0, cy = 0, r = 0;     // arc: circle centre and radius

    double at(double y) const {
        switch (curve) {
        case Curve::Line:
            return x0 + slope * (y - y0);
        case Curve::ArcLeft:
            return cx - disc_half_width(r, y - cy);
        case Curve::ArcRight:
            return cx + disc_half_width(r, y - cy);
        }
        return 0;
    }
};

// Pixels with at most this many partial polygons (and no discs) take the polygon-clipping path
// (Coverage::few_polygons) instead of the slab sweep: inclusion-exclusion costs 2^K - 1
// intersections, fewer operations than the sweep's up to K = 3.
inline constexpr int kFewPolygons = 3;
// Pixels with kFewPolygons + 1 .. kManyPolygons of them take the same function's other branch:
// the uncovered part of the pixel kept as disjoint convex pieces, cut by each polygon from the
// top down (its visible part is its intersection with them). Measured per pixel (1M-triangle
// benchmark and dense random scenes, the 2-vCPU build VM): K = 4: 0.8 us against the sweep's 1.6 us; K = 8:
// 2.7 against 5.8; K = 20-60: 5-15 us against 0.2-1.8 ms (the region empties early). Faster at
// every K measured, so the limit only bounds the scratch: above it, the sweep.
inline constexpr int kManyPolygons = 64;

struct PixelScratch {
    std::vector<Piece> pieces;
    std::vector<double> ys;
    std::vector<std::pair<double, int>> events; // (x at the slab's mid-height, piece)
    std::vector<int> counts;
    std::vector<DepthPlane> planes; // pixel-local depth planes of the primitives
    std::vector<double> j_prev, j_cur, gx, gy;
    std::vector<double> slab_gy; // per Gauss node and y-profile: shared by a slab's lines
    std::vector<int> prims, entries;
    // few_polygons: each candidate clipped to the pixel, and the intersections' scratch
    std::vector<glm::dvec2> clipped[kFewPolygons], clip_a, clip_b, clip_out;
    std::vector<int> order;
    // ... and the uncovered pieces: vertices flat, each piece a (first vertex, count) range.
    std::vector<glm::dvec2> region_v, next_v;
    std::vector<std::pair<int, int>> region, next_region;
    int below[kManyPolygons];
};

// One row's classification (classify_row), flat: per pixel an int or two, and the lists of
// the few pixels that need work chained through one array, so that a row costs no per-pixel
// vector and an interior pixel costs two int stores.
struct RowScratch {
    // Painter: base[x] is the topmost primitive covering pixel col0 + x fully (-1: none), and
    // the list from head[x] the primitives above it that touch it, bottommost first.
    // Depth test: base is unused and the list holds every touching primitive as
    // 2 * index + full, lowest index first.
    std::vector<int> base, head;
    std::vector<std::pair<int, int>> links;    // list nodes: (entry, next node or -1)
    std::vector<int> next_open;                // union-find: next pixel not yet fully covered
    std::vector<double> occluder_far;          // depth test: nearest full cover's far depth
    std::vector<std::pair<int, int>> touching; // depth test: (primitive, index of its span)
    std::vector<std::array<int, 4>> spans;

    void push(int x, int entry) {
        links.emplace_back(entry, head[x]);
        head[x] = int(links.size()) - 1;
    }
};

// What is visible in one pixel: who[k] (a primitive index, or -1 for the background) and its
// M integrals values[k * M + m] (M = 1: area).
struct VisibleParts {
    int M = 1;
    std::vector<int> who;
    std::vector<double> values;
    bool slow = false; // the slab integration was needed
};

class Coverage {
  public:
    // Prepares the primitives for the pixels [col0, col1) x [row0, row1) (indices may be
    // negative: the filtered renderer integrates a margin around the window), on `threads`
    // threads as parallel_for's (the result is the same for any count).
    Coverage(const WindowScene& scene, int col0, int col1, int row0, int row1, int threads = 1);
    // Scenes of fewer primitives are prepared by the calling thread alone, in one chunk.
    static constexpr std::size_t kOneChunkBelow = 4096;

    const WindowScene& scene() const { return scene_; }
    const WindowPrimitive& prim(int p) const { return scene_.primitives[p]; }

    // Classifies row j. Painter: the primitives that may be visible in pixel col0 + x, the
    // partial ones above its topmost full cover and that cover (the base); depth test: every
    // touching primitive (RowScratch).
    void classify_row(int j, RowScratch& rs) const;

    // After classify_row: the primitive that alone covers pixel col0 + x, -1 for the
    // background when nothing touches it, kNeedsWork otherwise (then call visible()).
    static constexpr int kNeedsWork = -2;
    int sole_cover(int x, const RowScratch& rs) const {
        const int h = rs.head[x];
        if (!scene_.depth_test) return h < 0 ? rs.base[x] : kNeedsWork;
        if (h < 0) return -1;
        const auto& [entry, next] = rs.links[h];
        return next < 0 && (entry & 1) ? entry >> 1 : kNeedsWork;
    }

    // The visible parts of pixel (col0 + x, j) after classify_row(j, rs).
    void visible(int x, int j, const RowScratch& rs, const WeightSet* weights, PixelScratch& ps,
                 VisibleParts& parts) const;

    // Visible integrals of `prims` (ascending) over pixel (i, j): out[k * M + m] for prims[k]
    // and out[prims.size() * M + m] for the uncovered part; M = weights ? weights->count() : 1.
    // Exact for polygons and discs in painter's order or, with the depth test, GL_LESS
    // (earlier wins ties).
    void integrate(int i, int j, std::span<const int> prims, const WeightSet* weights,
                   PixelScratch& ps, std::vector<double>& out) const;

    // Area of convex polygon p inside pixel (i, j), from its edges.
    double polygon_area_in_pixel(int p, int i, int j) const;

    // The same visible areas as integrate(i, j, prims, nullptr, ...) by clipping convex
    // polygons, when that is possible: every candidate a polygon, at most kManyPolygons of
    // them, and (depth test) each pair's depth order the same all over the pixel. Returns
    // false, leaving `out` unspecified, otherwise. Up to kFewPolygons: inclusion-exclusion;
    // more: the pixel's uncovered part cut into convex pieces (many_polygons).
    bool few_polygons(int i, int j, std::span<const int> prims, PixelScratch& ps,
                      std::vector<double>& out) const;

  private:
    // few_polygons' branch for more than kFewPolygons: `order` lists positions in prims
    // bottom to top.
    void many_polygons(int i, int j, std::span<const int> prims, PixelScratch& ps,
                       std::vector<double>& out) const;
    struct RowSpan {
        int touch0, touch1, full0, full1; // inclusive pixel ranges; empty when first > last
    };
    // A short primitive's span in one row, computed once by the constructor.
    struct RowEntry {
        int p;
        RowSpan span;
    };
    // A polygon edge that is not horizontal, as x = x0 + slope * (y - ylo) over [ylo, yhi].
    struct Edge {
        double ylo, yhi, x0, slope;
        bool left; // bounds the cross-section on the left (a counter-clockwise edge going down)
    };
    // Polygon p's edges into `out` (cleared first), horizontal ones left out: their ends are
    // the neighbouring edges' ends.
    static void edges_of(const WindowPrimitive& w, std::vector<Edge>& out);
    // Primitive w's span in row j; false when it touches no pixel of the row. `b`: its
    // bounds_of; `edges`: its edges_of (polygons).
    bool row_span(const WindowPrimitive& w, const Bounds& b, std::span<const Edge> edges, int j,
                  RowSpan& span) const;
    // A tall primitive's bounds and edges, taken from its vertices once: each row of each of
    // its bands spans it from these (10k triangles in 4096^2, all of them tall, one thread:
    // classifying the 4096 rows took 19.2 ms recomputing both per row, 16.3 ms from these).
    struct Tall {
        Bounds bounds;
        int p;
        int edge_count;
        std::array<Edge, WindowPolygon::kCapacity> edges; // a polygon's edges are its sides
        std::span<const Edge> edge_span() const { return {edges.data(), std::size_t(edge_count)}; }
    };
    // Depth test: drops primitives that a full-covering one hides everywhere in the pixel.
    // Returns true when a single full-covering primitive is all that is left.
    bool depth_prune(int i, int j, std::span<const int> entries, std::vector<int>& kept) const;
    void add_pieces(int p, int owner, int i, int j, std::vector<Piece>& pieces) const;
    // The three steps of integrate().
    void collect_boundaries(int i, int j, std::span<const int> prims, const WeightSet* weights,
                            PixelScratch& ps) const;
    void critical_ys(PixelScratch& ps) const;
    void sweep_slab(double ya, double yb, int K, const WeightSet* weights, PixelScratch& ps,
                    std::vector<double>& out) const;

    // Rows are classified from two lists, both ascending in p, merged topmost first:
    //  - short primitives (touching at most kShortRows rows): one RowEntry per row they touch,
    //    row_entries_[row_start_[r], row_start_[r + 1]) for row row0 + r. The spans are
    //    computed once, primitive by primitive, while its vertices are in cache. Computed
    //    row by row (1M triangles, 8-row bands) they cost 530 ms of a 2.4 s render: a band's
    //    primitives lie scattered over the arrays, a cache miss each; as entries, 15 ms.
    //  - tall ones: listed per band of kBandRows rows, band_talls_[band_start_[b],
    //    band_start_[b + 1]), and spanned row by row from their Tall records, so that a
    //    scene of large primitives costs 4 bytes per band crossed, not 20 per row.
    std::span<const RowEntry> row_entries(int j) const {
        const std::size_t r = std::size_t(j - row0_);
        return {row_entries_.data() + row_start_[r], row_entries_.data() + row_start_[r + 1]};
    }
    std::span<const int> band(int b) const { // indices into talls_
        return {band_talls_.data() + band_start_[b], band_talls_.data() + band_start_[b + 1]};
    }
    // Starts loading primitive p, which the row's pixels will read: classify_row calls it for
    // each primitive it lists in some pixel of the row. In a large scene the primitives that
    // meet in a pixel lie far apart in memory (1M triangles: 248 MB), and loads issued while
    // the row is classified overlap, where the pixels' own loads would stall one by one
    // (1M triangles, one thread: the rows took 730 ms without, 650 with).
    void prefetch(int p) const {
#if defined(__GNUC__) || defined(__clang__)
        const char* a = reinterpret_cast<const char*>(&scene_.primitives[std::size_t(p)]);
        for (std::size_t at = 0; at < sizeof(WindowPrimitive); at += 64) // 64 B cache lines
            __builtin_prefetch(a + at);
        __builtin_prefetch(a + sizeof(WindowPrimitive) - 1);
#else
        (void)p; // a hint only: without it the same loads happen later
#endif
    }
    // Calls visit(p, span) for every primitive touching row j, highest p first; visit
    // returns false to stop.
    template <class Visit> void for_each_in_row(int j, Visit&& visit) const;

    // The arrays are sized once (no regrowth copies) and, being megabytes for large scenes,
    // on huge pages (core/huge_pages.h): their page faults were a fifth of a 100k-triangle render.
    const WindowScene& scene_;
    int col0_, col1_, row0_, row1_;
    HugeVector<DepthPlane> planes_; // depth test only: copies, contiguous for its loops
    std::vector<std::size_t> row_start_;
    HugeVector<RowEntry> row_entries_;
    HugeVector<Tall> talls_; // ascending in p
    std::vector<std::uint32_t> band_start_;
    HugeVector<int> band_talls_;
    // At most 8 entries of 20 B (160 B) per short primitive, less than its WindowPrimitive's
    // own 248 B; a taller one costs its Tall (280 B) and 4 B per band instead.
    static constexpr int kShortRows = 8;
    static constexpr int kBandRows = 8;
};

} // namespace aa::ref::detail
