// The scene: what every sample draws and what the reference rasterizer integrates.
//
// A scene is a list of primitives in painter's order, a projection with glOrtho/glFrustum
// meaning, an optional modelview matrix and a window size. Window pixel (i, j) covers
// [i, i+1] x [j, j+1] with y up (GL window coordinates). Colours are linear RGBA in [0, 1].
// The file format (JSON) is documented in README.md; load_scene() is its only parser.
#pragma once

#include <filesystem>
#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace aa {

enum class PrimitiveType { Triangle, Line, Point };

// How a line ends (book 10.5: the brush's square and round ends). Butt: the width-wide
// rectangle between the two projected endpoints; Square: that rectangle lengthened by width/2
// at each end; Round: the butt rectangle and a half-disc of diameter width beyond each end.
enum class LineCap { Butt, Square, Round };
const char* cap_name(LineCap c); // "butt", "square", "round" (the scene file's words)

struct Primitive {
    PrimitiveType type = PrimitiveType::Triangle;
    // Object-space vertices: 3 for a triangle, 2 for a line, 1 for a point.
    std::vector<glm::dvec3> vertices;
    double width = 1.0; // line width in pixels: the ideal line is the width-wide rectangle
                        // between the two projected endpoints, with `caps` at its ends
    LineCap caps = LineCap::Butt; // lines only
    double size = 1.0;            // point diameter in pixels: the ideal point is that disc
    glm::dvec4 color{1.0};
    // Motion over the shutter interval: at time t in [0, 1] each vertex is first turned by
    // t * degrees about the line through rotate.center along rotate.axis (right-handed, as
    // glRotate), then moved by t * translate. degrees == 0: no rotation (and no cost).
    glm::dvec3 motion_translate{0.0};
    struct Rotation {
        glm::dvec3 center{0.0};
        glm::dvec3 axis{0.0, 0.0, 1.0}; // any non-zero length, as the file gave it
        double degrees = 0.0;
    } motion_rotate;

    bool rotates() const { return motion_rotate.degrees != 0.0; }
    bool moves() const { return motion_translate != glm::dvec3(0.0) || rotates(); }
    // Where object-space vertex v of this primitive is at time t: v + t * translate when it
    // does not rotate (bit for bit what it always was); the one definition both the GL side and
    // the reference use.
    glm::dvec3 at_time(const glm::dvec3& v, double t) const {
        return rotates() ? rotated(v, t) + t * motion_translate : v + t * motion_translate;
    }
    glm::dvec3 rotated(const glm::dvec3& v, double t) const; // the rotation part alone
};

struct Projection {
    enum class Kind { Ortho, Frustum };
    Kind kind = Kind::Ortho;
    double left = 0, right = 1, bottom = 0, top = 1, near = -1, far = 1;

    // The matrix glOrtho / glFrustum would build from these six numbers.
    glm::dmat4 matrix() const;
    // Eye-space extent of the view volume in x and y at the near plane (right-left, top-bottom):
    // what the book's pixel-to-eye conversion multiplies by.
    double eye_width() const { return right - left; }
    double eye_height() const { return top - bottom; }
};

struct Scene {
    std::string name = "scene"; // file stem, or the built-in scene's name
    int width = 64, height = 64;
    glm::dvec4 background{0.0, 0.0, 0.0, 1.0};
    Projection projection;
    glm::dmat4 modelview{1.0};
    bool depth_test = false; // false: painter's order, later primitives on top
    std::vector<Primitive> primitives;

    bool has_motion() const;
};

// Limits enforced by the loader (and by samples for --width/--height style flags).
inline constexpr int kMaxImageSize = 16384;
inline constexpr std::size_t kMaxPrimitives = 1000000;
// How far from the view a vertex may lie, in window pixels of its clip coordinates (x and y
// scaled by half the window, z and w by half its larger side): measured, a window-crossing edge
// of a triangle with vertices this far gives the very image it gives from 1e3 px on GL, and the
// exact reference moves by 4e-5; at 1e14 GL misses the emulation by 16/255 (README).
inline constexpr double kMaxCoordinatePx = 1e12;

// Refuses (BadInput naming origin and the vertex) a vertex, at either end of its motion, whose
// clip coordinates in window pixels exceed kMaxCoordinatePx: beyond it double rounding in the
// GL side's clipping and in the reference reaches a visible part of a pixel (README, "Scene
// files"). load_scene() calls it; parse_scene() and scene_from_json() keep any finite number,
// so that every scene survives its text form.
void check_scene_range(const Scene& scene, const std::string& origin);

// Parses and validates a scene. `origin` names the source in error messages (a file name).
// Throws BadInput with a one-line message naming origin and the offending field, e.g.
//   "scene.json: primitives[3].color[1]: expected a number in [0,1], got \"red\"".
Scene parse_scene(const std::string& json_text, const std::string& origin);
Scene scene_from_json(const nlohmann::json& j, const std::string& origin);
// Reads a file and parses it; unreadable files throw BadInput naming the path.
Scene load_scene(const std::filesystem::path& path);
// The inverse of scene_from_json (for writing generated scenes and for round-trip tests).
nlohmann::json scene_to_json(const Scene& scene);

} // namespace aa
