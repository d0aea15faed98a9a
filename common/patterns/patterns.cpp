#include "patterns/patterns.h"

#include "core/errors.h"
#include "patterns/rng.h"
#include "patterns/tables.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace aa {
namespace {

// Generated points are clamped below 1 so rounding can never put one on the next pixel.
double below_one(double v) {
    return std::min(v, std::nextafter(1.0, 0.0));
}

// rows x cols with rows the largest divisor of n not above sqrt(n): the most square strata.
std::pair<int, int> strata(int n) {
    int rows = 1;
    for (int r = 1; r * r <= n; ++r)
        if (n % r == 0) rows = r;
    return {rows, n / rows};
}

// grid: only counts whose most-square factorisation is at most 2:1 (1, 2, 4, 6, 8, 9, 12,
// 15, 16, ...). A 1 x n "grid" for a prime n is a row of points, not a grid; such counts
// are refused instead of silently degrading.
bool grid_supports(int n) {
    auto [rows, cols] = strata(n);
    return n >= 1 && n <= kMaxPatternCount && cols <= 2 * rows;
}

std::vector<glm::dvec2> grid(int n) {
    auto [rows, cols] = strata(n);
    std::vector<glm::dvec2> out;
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i)
            out.push_back({(i + 0.5) / cols, (j + 0.5) / rows});
    return out;
}

// One uniform point in each cell of the rows x cols strata (primes: 1 x n vertical strips,
// stratified in x only).
std::vector<glm::dvec2> jittered(int n, std::uint64_t seed) {
    auto [rows, cols] = strata(n);
    SplitMix64 rng(seed);
    std::vector<glm::dvec2> out;
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i) {
            double u = rng.uniform(), v = rng.uniform();
            out.push_back({below_one((i + u) / cols), below_one((j + v) / rows)});
        }
    return out;
}

// N-rooks (Latin hypercube): sample i in column i at a random x inside it, in the row given
// by a random permutation at a random y inside that row.
std::vector<glm::dvec2> rooks(int n, std::uint64_t seed) {
    SplitMix64 rng(seed);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    for (int i = n - 1; i > 0; --i)
        std::swap(perm[i], perm[rng.below(std::uint32_t(i) + 1)]);
    std::vector<glm::dvec2> out;
    for (int i = 0; i < n; ++i) {
        double u = rng.uniform(), v = rng.uniform();
        out.push_back({below_one((i + u) / n), below_one((perm[i] + v) / n)});
    }
    return out;
}

double radical_inverse(int base, unsigned i) {
    double inv = 1.0 / base, f = inv, r = 0;
    for (; i > 0; i /= base, f *= inv)
        r += f * (i % base);
    return r;
}

// Halton (2, 3) at indices 1..n: index 0 is (0, 0), the pixel corner, a poor first sample.
std::vector<glm::dvec2> halton(int n) {
    std::vector<glm::dvec2> out;
    for (int i = 1; i <= n; ++i)
        out.push_back({radical_inverse(2, i), radical_inverse(3, i)});
    return out;
}

// Roberts' R2: frac(0.5 + i * (1/g, 1/g^2)), g the plastic number (g^3 = g + 1). The 0.5
// offset puts the first point at the pixel centre (the book's third rule).
std::vector<glm::dvec2> r2(int n) {
    const double g = 1.32471795724474602596;
    const double a1 = 1.0 / g, a2 = 1.0 / (g * g);
    std::vector<glm::dvec2> out;
    for (int i = 0; i < n; ++i) {
        double x = 0.5 + a1 * i, y = 0.5 + a2 * i;
        out.push_back({below_one(x - std::floor(x)), below_one(y - std::floor(y))});
    }
    return out;
}

struct Family {
    const char* name;
    std::vector<int> (*counts)(); // empty: any count 1..kMaxPatternCount
    bool seeded;
};

std::vector<int> any_count() {
    return {};
}
std::vector<int> grid_counts() {
    std::vector<int> c;
    for (int n = 1; n <= kMaxPatternCount; ++n)
        if (grid_supports(n)) c.push_back(n);
    return c;
}

const std::vector<Family>& families() {
    static const std::vector<Family> f = {
        {"book", tables::book_counts, false},
        {"jitterh", tables::jitterh_counts, false},
        {"d3d", tables::d3d_counts, false},
        {"grid", grid_counts, false},
        {"jittered", any_count, true},
        {"rooks", any_count, true},
        {"halton", any_count, false},
        {"r2", any_count, false},
        {"optimized", tables::optimized_counts, false},
    };
    return f;
}

const Family& family(const std::string& name) {
    for (const auto& f : families())
        if (name == f.name) return f;
    std::string list;
    for (const auto& f : families())
        list += (list.empty() ? "" : ", ") + std::string(f.name);
    throw BadInput("unknown sample pattern '" + name + "' (supported: " + list + ")");
}

} // namespace

std::vector<std::string> pattern_names() {
    std::vector<std::string> n;
    for (const auto& f : families())
        n.push_back(f.name);
    return n;
}

std::vector<int> pattern_counts(const std::string& name) {
    return family(name).counts();
}

std::string pattern_count_list(const std::string& name) {
    const std::vector<int> counts = pattern_counts(name);
    if (counts.empty()) return "any count 1.." + std::to_string(kMaxPatternCount);
    std::ostringstream s;
    if (name == "grid") {
        // The full list is long; say the rule and the start.
        s << "rows x cols with rows <= cols <= 2 rows: ";
        for (std::size_t i = 0; i < 12 && i < counts.size(); ++i)
            s << counts[i] << ", ";
        s << "...";
        return s.str();
    }
    for (std::size_t i = 0; i < counts.size(); ++i)
        s << (i ? ", " : "") << counts[i];
    return s.str();
}

bool pattern_is_seeded(const std::string& name) {
    return family(name).seeded;
}

Pattern make_pattern(const std::string& name, int count, std::uint64_t seed) {
    const Family& f = family(name);
    std::vector<int> counts = f.counts();
    bool ok = counts.empty() ? (count >= 1 && count <= kMaxPatternCount)
                             : std::find(counts.begin(), counts.end(), count) != counts.end();
    if (!ok) {
        const std::string supported = pattern_count_list(name);
        throw BadInput("sample pattern '" + name + "' has no " + std::to_string(count) +
                       "-sample set (supported: " + supported + ")");
    }
    Pattern p;
    p.name = name;
    if (name == "book")
        p.positions = tables::book(count);
    else if (name == "jitterh")
        p.positions = tables::jitterh(count);
    else if (name == "d3d")
        p.positions = tables::d3d(count);
    else if (name == "optimized")
        p.positions = tables::optimized(count);
    else if (name == "grid")
        p.positions = grid(count);
    else if (name == "jittered")
        p.positions = jittered(count, seed);
    else if (name == "rooks")
        p.positions = rooks(count, seed);
    else if (name == "halton")
        p.positions = halton(count);
    else if (name == "r2")
        p.positions = r2(count);
    return p;
}

std::vector<WeightedSample> weighted_samples(const Pattern& pattern, const Filter& filter) {
    if (pattern.positions.empty())
        throw BadInput("weighted_samples: pattern '" + pattern.name + "' has no samples");
    const glm::dvec2 c{0.5, 0.5};
    const double stretch = 2.0 * filter.radius; // maps [0,1) onto the support
    std::vector<WeightedSample> out;
    double sum = 0;
    for (const auto& p : pattern.positions) {
        // stretch 1 (box): keep the positions bit-exact, (p - c) + c may round.
        glm::dvec2 q = stretch == 1.0 ? p : c + (p - c) * stretch;
        double w = filter.eval(q.x - c.x, q.y - c.y);
        out.push_back({q, w});
        sum += w;
    }
    if (!(sum > 0))
        throw BadInput("weighted_samples: every " + filter.name() + " weight is zero for '" +
                       pattern.name + "'");
    for (auto& s : out)
        s.weight /= sum;
    return out;
}

Filter filter_from_name(const std::string& name) {
    if (name == "box") return Filter::box();
    if (name == "tent") return Filter::tent();
    if (name == "gaussian") return Filter::gaussian();
    throw BadInput("unknown filter '" + name + "' (supported: box, tent, gaussian)");
}

void check_pattern_count(const std::string& name, int samples) {
    const std::vector<int> counts = pattern_counts(name);
    if (counts.empty() || std::find(counts.begin(), counts.end(), samples) != counts.end()) return;
    throw BadInput("--samples " + std::to_string(samples) + ": pattern '" + name +
                   "' has sets of " + pattern_count_list(name) +
                   " samples (choose another with --pattern)");
}

} // namespace aa
