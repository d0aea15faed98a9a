// The front-to-back order the book's polygon antialiasing needs (section 10.6: "sort the
// polygons front to back"), from window-space primitives (geometry/window.h). GL-free:
// polygon_smooth's technique sorts with it; the sample hands the saturate model that order.
//
//   Painter's scenes (depth_test false): later primitives are in front, so the order is the
//     file order reversed.
//   Depth-tested scenes: primitive A must come before B when their window shapes overlap (an
//     intersection of positive area) and A is nearer there. Their depth planes are affine, so
//     their difference over the convex overlap takes its extremes at the overlap's vertices:
//     all of one sign decides the pair (within kDepthTie both ways, the earlier primitive is
//     in front, as GL_LESS lets it be). Mixed signs mean the two interpenetrate inside the
//     overlap: no order is right for both sides of their intersection line; they are ordered by
//     the depth difference at the overlap's centroid and counted (the image is approximate
//     there). The pairwise constraints are then sorted topologically (Kahn, smallest index first
//     among the ready ones, so the order is deterministic and stays the file order where nothing
//     overlaps). A cycle (A over B over C over A, each pair alone sortable) cannot be sorted:
//     BadInput naming primitives of the cycle.
// Discs take part as their bounding squares (an overlap found is possibly not a real one: an
// extra constraint, which can only make a cycle where there is none with tight shapes).
#pragma once

#include "geometry/window.h"

#include <cstddef>
#include <vector>

namespace aa::geom {

struct DepthOrder {
    std::vector<std::size_t> front_to_back; // indices into WindowScene::primitives
    std::size_t overlapping_pairs = 0;      // pairs whose shapes overlap (depth-tested scenes)
    std::size_t interpenetrating_pairs = 0; // of those, pairs that cross inside the overlap
};

DepthOrder front_to_back_order(const WindowScene& scene);

} // namespace aa::geom
