// multisample's --passes K: where the K passes move the image, chosen for the driver's sample
// positions by a search over the edge-coverage error (patterns/edge_measure.h). The program
// hands pass_offsets to the technique (technique.h, Settings::pass_offsets) and reports the
// union's positions and error in --json.
#pragma once

#include "patterns/edge_measure.h"

#include <algorithm>
#include <glm/glm.hpp>
#include <numeric>
#include <vector>

namespace aa::multisample {

// The K pass offsets of MSAA with accumulation: pass k moves the image by o_k, so its samples
// see the scene at p_s - o_k, and the pixel sees the union of K copies of the driver's pattern.
// Every p_s - o_k must stay inside the pixel, or the pixel would average scene points of its
// neighbours (a wider filter than the box it is judged against); with the driver's positions
// spread over [1/8, 7/8] (llvmpipe) that leaves offsets in a box 1/N wide, so the K N
// positions form N clusters whatever the choice (the page measures what that costs). Within
// it the offsets start as an N-rooks set of step 1/(K N) centred on zero (x in pass order, y in
// the order k -> (g k) mod K, g coprime to K, the best g), then kRefineSweeps sweeps re-choose
// each offset on the lattice of step 1/(K N) given the others, keeping only improvements of
// the edge-coverage error (patterns/edge_measure.h) of the K N positions. Deterministic (ties
// keep the earlier candidate). The steps are multiples of
// 1/256 px while K N divides 256, so moving the geometry by o_k commutes with GL's 1/256 vertex
// snapping and the emulation with fixed geometry at p_s - o_k predicts the passes exactly.
struct PassOffsets {
    std::vector<glm::dvec2> offsets;   // per pass, in pixels
    std::vector<glm::dvec2> positions; // p_s - o_k, pass-major
    EdgeError edge;                    // of `positions`, on the full edge set
};
constexpr int kRefineSweeps = 2;

inline std::vector<glm::dvec2> union_of(const std::vector<glm::vec2>& driver,
                                        const std::vector<glm::dvec2>& offsets) {
    std::vector<glm::dvec2> positions;
    for (const glm::dvec2& o : offsets) {
        for (const glm::vec2& p : driver)
            positions.push_back(glm::dvec2(p) - o);
        if (driver.empty()) positions.push_back(glm::dvec2(0.5) - o);
    }
    return positions;
}

inline PassOffsets pass_offsets(const std::vector<glm::vec2>& driver, int passes) {
    if (passes == 1) return {{{0.0, 0.0}}, union_of(driver, {{0.0, 0.0}}), {}}; // nothing to place
    const int n = std::max<int>(1, int(driver.size()));
    const int cells = n * passes; // candidates per axis
    const double step = 1.0 / cells;
    // A coarse edge set (every 4 degrees, 16 offsets) ranks the candidates; the result is
    // measured on the full one.
    const EdgeSet coarse = make_edge_set(45, 16);
    std::vector<glm::dvec2> chosen;
    double chosen_e = 0.0;
    for (int g = 1; g <= passes; ++g) { // the rooks start
        if (std::gcd(g, passes) != 1) continue;
        std::vector<glm::dvec2> rooks;
        const double centre = (passes - 1) / 2.0;
        for (int k = 0; k < passes; ++k)
            rooks.push_back({(k - centre) * step, ((g * k) % passes - centre) * step});
        const double e = edge_error(union_of(driver, rooks), coarse).rms;
        if (chosen.empty() || e < chosen_e) chosen = rooks, chosen_e = e;
    }
    auto inside = [&](glm::dvec2 o) {
        for (const glm::dvec2& q : union_of(driver, {o}))
            if (q.x < 0.0 || q.x >= 1.0 || q.y < 0.0 || q.y >= 1.0) return false;
        return true;
    };
    auto best_for = [&](std::size_t slot) {
        glm::dvec2 best_o = chosen[slot];
        double best_e = edge_error(union_of(driver, chosen), coarse).rms;
        for (int j = 0; j < cells; ++j)
            for (int i = 0; i < cells; ++i) {
                const glm::dvec2 o{(i - cells / 2) * step, (j - cells / 2) * step};
                if (!inside(o)) continue;
                chosen[slot] = o;
                const double e = edge_error(union_of(driver, chosen), coarse).rms;
                if (e < best_e) best_e = e, best_o = chosen[slot];
            }
        chosen[slot] = best_o;
    };
    for (int sweep = 0; sweep < kRefineSweeps; ++sweep)
        for (std::size_t k = 0; k < chosen.size(); ++k)
            best_for(k);
    PassOffsets result{chosen, union_of(driver, chosen), {}};
    result.edge = edge_error(result.positions, make_edge_set());
    return result;
}

} // namespace aa::multisample
