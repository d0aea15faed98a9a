// The front-to-back order of window primitives lives in the geometry module
// (geometry/depth_order.h: the GL side sorts with it); the reference keeps its names.
#pragma once

#include "geometry/depth_order.h"
#include "reference/reference.h"

namespace aa::ref {

using geom::DepthOrder;
using geom::front_to_back_order;

} // namespace aa::ref
