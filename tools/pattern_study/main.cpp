// pattern_study --out DIR [--max-count N] [--seeds S] [--optimize]
//
// Writes DIR/pattern_study.csv and .json (every family at every count up to N: edge error,
// structure), DIR/rules.csv (the book's three rules as measured effects) and, with
// --optimize, DIR/optimized_tables.inc (the annealed tables in the format of
// common/patterns/optimized_tables.inc) plus DIR/optimized.csv.
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "patterns/edge_measure.h"
#include "patterns/optimize.h"
#include "patterns/patterns.h"
#include "patterns/tables.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace fs = std::filesystem;
using aa::EdgeError;
using aa::EdgeSet;

namespace {

std::string num(double v, int digits = 6) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

int distinct(const std::vector<glm::dvec2>& p, int axis) {
    std::vector<double> v;
    for (auto q : p)
        v.push_back(q[axis]);
    std::sort(v.begin(), v.end());
    int n = v.empty() ? 0 : 1;
    for (std::size_t i = 1; i < v.size(); ++i)
        if (v[i] - v[i - 1] > 1e-9) ++n;
    return n;
}

double min_distance(const std::vector<glm::dvec2>& p) {
    double m = p.size() < 2 ? 0.0 : 1e9;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j)
            m = std::min(m, std::hypot(p[i].x - p[j].x, p[i].y - p[j].y));
    return m;
}

double centre_distance(const std::vector<glm::dvec2>& p) {
    double m = 1e9;
    for (auto q : p)
        m = std::min(m, std::hypot(q.x - 0.5, q.y - 0.5));
    return m;
}

// The edges whose line passes within `r` of the pixel centre (|d| <= r).
EdgeSet central_edges(const EdgeSet& all, double r) {
    EdgeSet s;
    s.angles = all.angles;
    for (std::size_t e = 0; e < all.size(); ++e) {
        if (std::abs(all.offset[e]) > r) continue;
        s.normal.push_back(all.normal[e]);
        s.offset.push_back(all.offset[e]);
        s.area.push_back(all.area[e]);
        s.angle_deg.push_back(all.angle_deg[e]);
    }
    return s;
}

struct Row {
    std::string family;
    int count = 0;
    std::string seed; // empty for unseeded families
    EdgeError err;
    aa::BarStats bar;
    int dx = 0, dy = 0;
    double min_dist = 0, centre_dist = 0, mean_dx = 0, mean_dy = 0;
    std::optional<double> seed_mean, seed_sd;
    std::optional<bool> beats_book;
};

Row measure(const std::string& family, int count, const EdgeSet& edges, int seeds) {
    Row r;
    r.family = family;
    r.count = count;
    bool seeded = aa::pattern_is_seeded(family);
    if (seeded) r.seed = "1";
    auto p = aa::make_pattern(family, count, 1).positions;
    r.err = aa::edge_error(p, edges);
    r.bar = aa::bar_study(p);
    r.dx = distinct(p, 0);
    r.dy = distinct(p, 1);
    r.min_dist = min_distance(p);
    r.centre_dist = centre_distance(p);
    for (auto q : p)
        r.mean_dx += (q.x - 0.5) / p.size(), r.mean_dy += (q.y - 0.5) / p.size();
    if (seeded && seeds > 1) {
        double s = 0, s2 = 0;
        for (int k = 1; k <= seeds; ++k) {
            double v = aa::edge_error(aa::make_pattern(family, count, k).positions, edges).rms;
            s += v, s2 += v * v;
        }
        double mean = s / seeds;
        r.seed_mean = mean;
        r.seed_sd = std::sqrt(std::max(0.0, s2 / seeds - mean * mean));
    }
    return r;
}

std::vector<int> study_counts(int max_count) {
    std::set<int> c;
    for (const auto& name : aa::pattern_names())
        for (int n : aa::pattern_counts(name))
            if (name != "grid") c.insert(n); // grid lists every count; use the tables' counts
    std::vector<int> out;
    for (int n : c)
        if (n <= max_count) out.push_back(n);
    return out;
}

bool supports(const std::string& family, int n) {
    auto c = aa::pattern_counts(family);
    return c.empty() ? n >= 1 && n <= aa::kMaxPatternCount : std::count(c.begin(), c.end(), n);
}

std::string opt(const std::optional<double>& v) {
    return v ? num(*v) : "";
}

void write_study(const fs::path& dir, const std::vector<Row>& rows, const EdgeSet& edges,
                 int seeds) {
    std::ostringstream csv;
    csv << "family,count,seed,rms_edge_error,max_edge_error,rms_near_vertical,"
           "rms_near_horizontal,rms_diagonal,bar_hit_rate,bar_rms,distinct_x,distinct_y,"
           "unique_xy,min_distance,centre_distance,mean_dx,mean_dy,rms_seed_mean,rms_seed_sd,"
           "beats_book\n";
    nlohmann::json j;
    j["edges"] = {{"angles", edges.angles},
                  {"offsets", edges.offsets},
                  {"count", edges.size()},
                  {"weights", "box"}};
    j["seeds_for_mean"] = seeds;
    j["rows"] = nlohmann::json::array();
    for (const auto& r : rows) {
        bool unique = r.dx == r.count && r.dy == r.count; // every x and every y distinct
        csv << r.family << ',' << r.count << ',' << r.seed << ',' << num(r.err.rms) << ','
            << num(r.err.max) << ',' << num(r.err.rms_near_vertical) << ','
            << num(r.err.rms_near_horizontal) << ',' << num(r.err.rms_diagonal) << ','
            << num(r.bar.hit_rate) << ',' << num(r.bar.rms) << ',' << r.dx << ',' << r.dy << ','
            << (unique ? "yes" : "no") << ',' << num(r.min_dist) << ',' << num(r.centre_dist) << ','
            << num(r.mean_dx) << ',' << num(r.mean_dy) << ',' << opt(r.seed_mean) << ','
            << opt(r.seed_sd) << ',' << (r.beats_book ? (*r.beats_book ? "yes" : "no") : "")
            << '\n';
        nlohmann::json o = {{"family", r.family},
                            {"count", r.count},
                            {"rms_edge_error", r.err.rms},
                            {"max_edge_error", r.err.max},
                            {"rms_near_vertical", r.err.rms_near_vertical},
                            {"rms_near_horizontal", r.err.rms_near_horizontal},
                            {"rms_diagonal", r.err.rms_diagonal},
                            {"bar_hit_rate", r.bar.hit_rate},
                            {"bar_rms", r.bar.rms},
                            {"distinct_x", r.dx},
                            {"distinct_y", r.dy},
                            {"unique_xy", unique},
                            {"min_distance", r.min_dist},
                            {"centre_distance", r.centre_dist},
                            {"mean_offset", {r.mean_dx, r.mean_dy}}};
        if (!r.seed.empty()) o["seed"] = std::stoi(r.seed);
        if (r.seed_mean) o["rms_seed_mean"] = *r.seed_mean, o["rms_seed_sd"] = *r.seed_sd;
        if (r.beats_book) o["beats_book"] = *r.beats_book;
        j["rows"].push_back(o);
    }
    aa::write_text_atomically(dir / "pattern_study.csv", csv.str());
    aa::write_text_atomically(dir / "pattern_study.json", j.dump(2) + "\n");
}

// ---- rules.csv ------------------------------------------------------------------------------

struct RuleRow {
    std::string rule;   // which of the book's three rules
    int count;          // N
    std::string metric; // what was measured
    std::string a;      // the set without the rule's property
    double va;
    std::string b; // the set with it
    double vb;
    bool higher_is_better; // false for errors
    std::string what;      // one line: what the row compares
};

// The rule's prediction is that b is better than a; say what the numbers show.
std::string verdict(const RuleRow& r) {
    double gain = r.higher_is_better ? (r.vb - r.va) / std::max(r.va, 1e-12)
                                     : (r.va - r.vb) / std::max(r.va, 1e-12);
    if (std::abs(gain) < 0.02) return "no clear effect (<2%)";
    return gain > 0 ? "supports the rule (" + num(100 * gain, 3) + "% better)"
                    : "against the rule (" + num(-100 * gain, 3) + "% worse)";
}

std::string csv_quote(const std::string& s) {
    std::string q = "\"";
    for (char c : s)
        q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// What an annealed set is held to, besides its count.
struct Constraints {
    int lattice = 256;         // positions on a lattice x lattice grid of the pixel
    bool cell_centres = false; // at the lattice cells' centres rather than their corners
    bool n_rooks = false;      // one sample per row and per column of the lattice
    bool pin_centre = false;   // one sample fixed at (0.5, 0.5)
};

aa::OptimizeResult anneal(int count, const Constraints& c, const EdgeSet& edges, int iterations) {
    aa::OptimizeOptions o;
    o.count = count;
    o.lattice = c.lattice;
    o.cell_centres = c.cell_centres;
    o.n_rooks = c.n_rooks;
    o.pin_centre = c.pin_centre;
    o.iterations = iterations;
    o.restarts = 2;
    o.seed = 7;
    return aa::optimize_pattern(o, edges);
}

std::vector<glm::dvec2> positions(const char* family, int n) {
    return aa::make_pattern(family, n).positions;
}

// Rule 1: a subpixel grid at least 4x the sample rate in each direction.
void rule_subpixel_grid(const EdgeSet& edges, int iterations, std::vector<RuleRow>& out) {
    const std::string err = "rms_edge_error";
    // The best set the annealer finds on an S x S lattice of cell centres, S = m * sqrt(N), m = 1,
    // 2, 4, 8.
    for (int n : {4, 16}) {
        int rate = int(std::lround(std::sqrt(n)));
        std::map<int, double> best, vert;
        for (int m : {1, 2, 4, 8}) {
            auto r = anneal(n, {.lattice = m * rate, .cell_centres = true}, edges, iterations);
            best[m] = r.error.rms;
            vert[m] = r.error.rms_near_vertical;
        }
        auto lat = [&](int m) {
            return std::to_string(m * rate) + "x" + std::to_string(m * rate) + " lattice (" +
                   std::to_string(m) + "x the sample rate)";
        };
        for (int m : {1, 2}) {
            out.push_back({"1 subpixel grid >= 4x", n, err + " (best found)", lat(m), best[m],
                           lat(4), best[4], false,
                           "best annealed set on a coarser vs a 4x lattice (at 1x the only set "
                           "is the regular grid)"});
            out.push_back({"1 subpixel grid >= 4x", n, "rms_near_vertical (of those sets)", lat(m),
                           vert[m], lat(4), vert[4], false,
                           "the same sets on near-vertical edges"});
        }
        out.push_back({"1 subpixel grid >= 4x", n, err + " (best found)", lat(4), best[4], lat(8),
                       best[8], false, "does a lattice finer than 4x still help?"});
    }
}

// Rule 2: unique x and y coordinates.
void rule_unique_xy(const EdgeSet& edges, int iterations, std::vector<RuleRow>& out) {
    const std::string err = "rms_edge_error";
    auto g = aa::edge_error(positions("grid", 4), edges),
         b = aa::edge_error(positions("book", 4), edges);
    out.push_back({"2 unique x and y", 4, "rms_near_vertical", "grid 4 (2 distinct x)",
                   g.rms_near_vertical, "book 4 (4 distinct x)", b.rms_near_vertical, false,
                   "the book's moving-rectangle example: 2 vs 4 distinct x on near-vertical "
                   "edges"});
    out.push_back({"2 unique x and y", 4, "bar_hit_rate (1/8 px wide vertical bar)",
                   "grid 4 (2 distinct x)", aa::bar_study(positions("grid", 4)).hit_rate,
                   "book 4 (4 distinct x)", aa::bar_study(positions("book", 4)).hit_rate, true,
                   "share of bar positions inside the pixel seen by at least one sample"});
    out.push_back({"2 unique x and y", 4, "rms over near-axis edges",
                   "book 4 near-horizontal (2 distinct y)", b.rms_near_horizontal,
                   "book 4 near-vertical (4 distinct x)", b.rms_near_vertical, false,
                   "the book's 4-set follows the rule in x only"});
    auto g16 = aa::edge_error(positions("grid", 16), edges);
    double rk = 0, rk_all = 0;
    for (int s = 1; s <= 16; ++s) {
        auto e = aa::edge_error(aa::make_pattern("rooks", 16, s).positions, edges);
        rk += e.rms_near_vertical / 16, rk_all += e.rms / 16;
    }
    out.push_back({"2 unique x and y", 16, "rms_near_vertical", "grid 16 (4 distinct x)",
                   g16.rms_near_vertical, "rooks 16 (mean of seeds 1..16)", rk, false,
                   "random N-rooks vs the regular grid on near-vertical edges"});
    out.push_back({"2 unique x and y", 16, err, "grid 16 (4 distinct x)", g16.rms,
                   "rooks 16 (mean of seeds 1..16)", rk_all, false,
                   "the same sets over all edges"});
    auto free16 = anneal(16, {}, edges, iterations).error;
    auto rook16 = anneal(16, {.n_rooks = true}, edges, iterations).error;
    out.push_back({"2 unique x and y", 16, err + " (best found)", "free positions on 1/256",
                   free16.rms, "N-rooks on 1/256", rook16.rms, false,
                   "what the N-rooks constraint costs or buys at the optimum"});
    out.push_back({"2 unique x and y", 16, "rms_near_vertical (of those sets)",
                   "free positions on 1/256", free16.rms_near_vertical, "N-rooks on 1/256",
                   rook16.rms_near_vertical, false, "the same sets on near-vertical edges"});
}

// Rule 3: one sample close to the pixel centre.
void rule_centre_sample(const EdgeSet& edges, int iterations, std::vector<RuleRow>& out) {
    const std::string err = "rms_edge_error";
    EdgeSet central = central_edges(edges, 0.125);
    for (int n : {5, 9}) {
        auto free = anneal(n, {.n_rooks = true}, edges, iterations);
        auto pin = anneal(n, {.n_rooks = true, .pin_centre = true}, edges, iterations);
        out.push_back({"3 sample near the centre", n, err + " (best found)", "N-rooks, free",
                       free.error.rms, "N-rooks with a sample at (0.5,0.5)", pin.error.rms, false,
                       "what pinning a centre sample costs or buys at the optimum"});
        out.push_back({"3 sample near the centre", n,
                       "rms over edges within 1/8 px of the centre (of those sets)",
                       "N-rooks, free", aa::edge_error(free.positions, central).rms,
                       "N-rooks with a sample at (0.5,0.5)",
                       aa::edge_error(pin.positions, central).rms, false,
                       "edges through the middle of the pixel, where the centre sample sits"});
    }
    {
        auto corners = positions("book", 5);
        corners.erase(corners.begin()); // drop (0.5, 0.5): the 4 outer points
        out.push_back({"3 sample near the centre", 5, "rms over edges within 1/8 px of the centre",
                       "book 5 without its centre sample (4 points)",
                       aa::edge_error(corners, central).rms, "book 5",
                       aa::edge_error(positions("book", 5), central).rms, false,
                       "adding the centre sample to the 4 outer points of the 5-set"});
    }
}

std::vector<RuleRow> rules(const EdgeSet& edges, int iterations) {
    std::vector<RuleRow> out;
    rule_subpixel_grid(edges, iterations, out);
    rule_unique_xy(edges, iterations, out);
    rule_centre_sample(edges, iterations, out);
    return out;
}

void write_rules(const fs::path& dir, const std::vector<RuleRow>& rows) {
    std::ostringstream csv;
    csv << "rule,count,metric,a,value_a,b,value_b,higher_is_better,verdict,explanation\n";
    for (const auto& r : rows)
        csv << csv_quote(r.rule) << ',' << r.count << ',' << csv_quote(r.metric) << ','
            << csv_quote(r.a) << ',' << num(r.va) << ',' << csv_quote(r.b) << ',' << num(r.vb)
            << ',' << (r.higher_is_better ? "yes" : "no") << ',' << csv_quote(verdict(r)) << ','
            << csv_quote(r.what) << '\n';
    aa::write_text_atomically(dir / "rules.csv", csv.str());
}

// ---- --optimize -----------------------------------------------------------------------------

// Per N, anneals under a few objective weightings and keeps the set that beats the book on
// rms (required if any does), then on the most of max and near-axis rms, then lowest rms.
void write_optimized(const fs::path& dir, const EdgeSet& edges, int iterations, int restarts) {
    const std::vector<std::pair<double, double>> weights = {
        {0, 0}, {0.1, 0.5}, {0.5, 0.5}, {1, 1}, {2, 0.5}};
    auto axis = [](const EdgeError& e) {
        return std::max(e.rms_near_vertical, e.rms_near_horizontal);
    };
    std::ostringstream inc, csv;
    inc << "// Generated by pattern_study --optimize: N-rooks on the 1/256 lattice, annealed\n"
        << "// (iterations " << iterations << ", restarts " << restarts << ", seed 1) for each\n"
        << "// objective rms + a max + b max(rms_near_vertical, rms_near_horizontal) with\n"
        << "// (a, b) in {(0,0) (0.1,0.5) (0.5,0.5) (1,1) (2,0.5)}; kept per N: the set that "
           "beats\n"
        << "// the book on rms, then on most of (max, near-axis rms), then the lowest rms.\n"
        << "// {count, rms, max, {{kx, ky}, ...}}: position = k / 256.\n";
    csv << "count,weight_max,weight_axis,book_rms,optimized_rms,book_max,optimized_max,book_axis,"
           "optimized_axis,beats_book_rms,beats_book_max,beats_book_axis\n";
    for (int n : aa::tables::book_counts()) {
        auto book = aa::edge_error(aa::tables::book(n), edges);
        std::optional<aa::OptimizeResult> best;
        std::pair<double, double> best_w;
        // "Beats" needs a margin: equal sets' errors differ by float noise (1e-16).
        auto lt = [](double a, double b) { return a < b - 1e-12; };
        auto score = [&](const EdgeError& e) {
            return std::tuple(lt(e.rms, book.rms),
                              int(lt(e.max, book.max)) + int(lt(axis(e), axis(book))), -e.rms);
        };
        for (auto w : weights) {
            aa::OptimizeOptions o; // defaults: N-rooks on the 1/256 corner lattice, seed 1
            o.count = n;
            o.iterations = iterations;
            o.restarts = restarts;
            o.weight_max = w.first;
            o.weight_axis = w.second;
            auto r = aa::optimize_pattern(o, edges);
            if (!best || score(r.error) > score(best->error)) best = r, best_w = w;
        }
        const auto& r = *best;
        char buf[96];
        std::snprintf(buf, sizeof buf, "{%d, %.17g, %.17g, {", n, r.error.rms, r.error.max);
        inc << buf;
        for (std::size_t i = 0; i < r.cells.size(); ++i)
            inc << (i ? ", " : "") << '{' << r.cells[i].x << ", " << r.cells[i].y << '}';
        inc << "}},\n";
        auto yes = [](bool b) { return b ? "yes" : "no"; };
        csv << n << ',' << best_w.first << ',' << best_w.second << ',' << num(book.rms) << ','
            << num(r.error.rms) << ',' << num(book.max) << ',' << num(r.error.max) << ','
            << num(axis(book)) << ',' << num(axis(r.error)) << ',' << yes(lt(r.error.rms, book.rms))
            << ',' << yes(lt(r.error.max, book.max)) << ',' << yes(lt(axis(r.error), axis(book)))
            << '\n';
        std::cerr << "optimized " << n << ": rms " << r.error.rms << " (book " << book.rms << ")\n";
    }
    aa::write_text_atomically(dir / "optimized_tables.inc", inc.str());
    aa::write_text_atomically(dir / "optimized.csv", csv.str());
}

int run(int argc, char** argv) {
    CLI::App app{"Ranks sample patterns by edge-coverage error; measures the book's rules.",
                 "pattern_study"};
    std::string out;
    int max_count = 66, seeds = 16, iterations = 40000, restarts = 4, rule_iterations = 6000;
    bool optimize = false;
    app.add_option("--out", out, "output folder (created if missing)")->required();
    app.add_option("--max-count", max_count, "largest sample count studied")
        ->check(aa::IntegerIn(1, aa::kMaxPatternCount));
    app.add_option("--seeds", seeds, "seeds averaged for the seeded families")
        ->check(aa::IntegerIn(1, 1000));
    app.add_option("--rule-iterations", rule_iterations,
                   "annealing moves per run in the rules study")
        ->check(aa::IntegerIn(100, 1000000));
    app.add_flag("--optimize", optimize,
                 "also anneal the optimized tables (slow) into optimized_tables.inc");
    app.add_option("--iterations", iterations, "annealing moves per restart for --optimize")
        ->check(aa::IntegerIn(100, 10000000));
    app.add_option("--restarts", restarts, "restarts for --optimize")->check(aa::IntegerIn(1, 64));
    aa::parse_cli(app, argc, argv);

    fs::path dir(out);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw aa::BadInput("--out '" + out + "' is not a folder");
    aa::check_writable(dir / "pattern_study.csv"); // fail fast, before the work

    const EdgeSet edges = aa::make_edge_set();
    std::vector<Row> rows;
    for (const auto& family : aa::pattern_names())
        for (int n : study_counts(max_count))
            if (supports(family, n)) rows.push_back(measure(family, n, edges, seeds));
    // Mark every row against the book at the same count.
    std::map<int, double> book;
    for (const auto& r : rows)
        if (r.family == "book") book[r.count] = r.err.rms;
    for (auto& r : rows)
        if (r.family != "book" && book.count(r.count)) r.beats_book = r.err.rms < book[r.count];

    write_study(dir, rows, edges, seeds);
    write_rules(dir, rules(edges, rule_iterations));
    if (optimize) write_optimized(dir, edges, iterations, restarts);
    return aa::kExitOk;
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    return aa::tool_main("pattern_study", argc, argv, run);
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
