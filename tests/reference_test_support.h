// Shared by the test_reference*.cpp files (the test_reference executable): colours and the
// builders of pixel-unit scenes and their primitives that the reference rasterizer's tests use
// (scene/build.h, with the tests' default colours).
#pragma once

#include "scene/build.h"
#include "scene/scene.h"

namespace aa::ref::test {

inline const glm::dvec4 kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kClear{0, 0, 0, 0};

// Object coordinates are window pixels: glOrtho(0, w, 0, h, -1, 1), identity model-view.
inline Scene pixel_scene(int w, int h) {
    return build::pixel_scene("scene", w, h, kClear);
}

inline Primitive triangle(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec4 color = kRed) {
    return build::triangle({a, 0}, {b, 0}, {c, 0}, color);
}

inline Primitive point(glm::dvec2 c, double size, glm::dvec4 color = kRed) {
    return build::point({c, 0}, size, color);
}

inline Primitive line(glm::dvec2 a, glm::dvec2 b, double width, glm::dvec4 color = kRed,
                      LineCap caps = LineCap::Butt) {
    return build::line({a, 0}, {b, 0}, width, color, caps);
}

} // namespace aa::ref::test
