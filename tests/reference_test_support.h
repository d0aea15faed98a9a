// Shared by the test_reference*.cpp files (the test_reference executable): colours and the
// builders of pixel-unit scenes and their primitives that the reference rasterizer's tests use.
#pragma once

#include "scene/scene.h"

namespace aa::ref::test {

inline const glm::dvec4 kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kClear{0, 0, 0, 0};

// Object coordinates are window pixels: glOrtho(0, w, 0, h, -1, 1), identity model-view.
inline Scene pixel_scene(int w, int h) {
    Scene s;
    s.width = w;
    s.height = h;
    s.background = kClear;
    s.projection = {Projection::Kind::Ortho, 0, double(w), 0, double(h), -1, 1};
    return s;
}

inline Primitive triangle(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec4 color = kRed) {
    Primitive p;
    p.type = PrimitiveType::Triangle;
    p.vertices = {{a, 0}, {b, 0}, {c, 0}};
    p.color = color;
    return p;
}

inline Primitive point(glm::dvec2 c, double size, glm::dvec4 color = kRed) {
    Primitive p;
    p.type = PrimitiveType::Point;
    p.vertices = {{c, 0}};
    p.size = size;
    p.color = color;
    return p;
}

inline Primitive line(glm::dvec2 a, glm::dvec2 b, double width, glm::dvec4 color = kRed) {
    Primitive p;
    p.type = PrimitiveType::Line;
    p.vertices = {{a, 0}, {b, 0}};
    p.width = width;
    p.color = color;
    return p;
}

} // namespace aa::ref::test
