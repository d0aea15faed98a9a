// Builders for scenes made in code: the built-in scenes, the samples' own layouts, the brush
// shapes of the reference and the tests. One definition of "a line", "a point", "a scene in
// pixel units", so that every such scene means what a scene file with the same numbers means.
#pragma once

#include "scene/scene.h"

#include <string>

namespace aa::build {

inline Primitive triangle(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec4 color) {
    Primitive p;
    p.type = PrimitiveType::Triangle;
    p.vertices = {a, b, c};
    p.color = color;
    return p;
}

inline Primitive line(glm::dvec3 a, glm::dvec3 b, double width, glm::dvec4 color,
                      LineCap caps = LineCap::Butt) {
    Primitive p;
    p.type = PrimitiveType::Line;
    p.vertices = {a, b};
    p.width = width;
    p.caps = caps;
    p.color = color;
    return p;
}

inline Primitive point(glm::dvec3 c, double size, glm::dvec4 color) {
    Primitive p;
    p.type = PrimitiveType::Point;
    p.vertices = {c};
    p.size = size;
    p.color = color;
    return p;
}

// A scene whose object coordinates are window pixels: glOrtho(0, width, 0, height, -1, 1).
inline Scene pixel_scene(std::string name, int width, int height, glm::dvec4 background) {
    Scene s;
    s.name = std::move(name);
    s.width = width;
    s.height = height;
    s.background = background;
    s.projection = {Projection::Kind::Ortho, 0, double(width), 0, double(height), -1, 1};
    return s;
}

} // namespace aa::build
