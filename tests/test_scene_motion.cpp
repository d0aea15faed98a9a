// Scene motion: "motion": {"translate": [...], "rotate": {"center", "axis", "degrees"}}
// (common/scene/scene.cpp): where a vertex is at time t, the loader's one-line errors, and the
// text form's round trip.
#include "core/errors.h"
#include "scene/scene.h"

#include <catch2/catch.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

using aa::BadInput;
using nlohmann::json;

namespace {

const std::string kOrigin = "m.json";

// One triangle turning a quarter turn about (1, 1, 0) while moving 10 to the right.
json turning_scene() {
    return json::parse(R"({
        "width": 32, "height": 32, "projection": {"ortho": [0, 32, 0, 32, -1, 1]},
        "primitives": [
            {"type": "triangle", "vertices": [[2,1,0],[3,1,0],[2,3,0]], "color": [1,1,1,1],
             "motion": {"translate": [10, 0, 0],
                        "rotate": {"center": [1, 1, 0], "axis": [0, 0, 2], "degrees": 90}}},
            {"type": "point", "position": [5,5,0], "color": [1,1,1,1]}
        ]})");
}

json with(const std::string& pointer, const json& value) {
    json j = turning_scene();
    j[json::json_pointer(pointer)] = value;
    return j;
}

json without(const std::string& parent, const std::string& key) {
    json j = turning_scene();
    j[json::json_pointer(parent)].erase(key);
    return j;
}

void require_bad(const std::string& text, std::initializer_list<std::string> words) {
    std::string msg;
    try {
        aa::parse_scene(text, kOrigin);
    } catch (const BadInput& e) {
        msg = e.what();
    }
    INFO("input: " << text);
    INFO("message: " << msg);
    REQUIRE(msg.rfind(kOrigin + ": ", 0) == 0);
    REQUIRE(msg.find('\n') == std::string::npos);
    for (const std::string& w : words)
        CHECK_THAT(msg, Catch::Matchers::Contains(w));
}
void require_bad(const json& j, std::initializer_list<std::string> words) {
    require_bad(j.dump(), words);
}

// Distances of a few 1e-15: the rotation is computed with sin and cos in double.
constexpr double kRoundoff = 1e-12;

void require_near(const glm::dvec3& a, const glm::dvec3& b) {
    INFO("got (" << a.x << ", " << a.y << ", " << a.z << "), want (" << b.x << ", " << b.y << ", "
                 << b.z << ")");
    REQUIRE(glm::length(a - b) < kRoundoff);
}

} // namespace

TEST_CASE("a rotation turns about its centre, then the translation moves, both linear in t") {
    const aa::Scene s = aa::parse_scene(turning_scene().dump(), kOrigin);
    const aa::Primitive& p = s.primitives[0];
    REQUIRE(p.rotates());
    REQUIRE(p.moves());
    CHECK(p.motion_rotate.axis == glm::dvec3(0, 0, 2)); // kept as written, normalised in use
    const glm::dvec3 v = p.vertices[0];                 // (2, 1, 0): 1 right of the centre
    CHECK(p.at_time(v, 0.0) == v);                      // exactly the file's vertex at t = 0
    // Right-handed about +z (counter-clockwise seen from +z, as glRotate): (2,1) -> (1,2) at a
    // quarter turn, then 10 to the right. Translating first would turn (12,1) to (1,12).
    require_near(p.at_time(v, 1.0), {11, 2, 0});
    // Half the time: 45 degrees and 5 to the right.
    const double h = std::sqrt(0.5);
    require_near(p.at_time(v, 0.5), {1 + h + 5, 1 + h, 0});
    // The centre itself only translates.
    require_near(p.at_time(p.motion_rotate.center, 0.7), {1 + 7, 1, 0});
    // Distances to the axis are kept: a turn is rigid.
    const glm::dvec3 w = p.vertices[2]; // (2, 3, 0)
    CHECK(std::abs(glm::length(p.rotated(w, 0.3) - p.motion_rotate.center) -
                   glm::length(w - p.motion_rotate.center)) < kRoundoff);
    // A negative angle turns the other way.
    aa::Primitive q = p;
    q.motion_rotate.degrees = -90;
    q.motion_translate = glm::dvec3(0.0);
    require_near(q.at_time(v, 1.0), {1, 0, 0});
    // An axis along x turns y into z.
    q.motion_rotate = {{0, 0, 0}, {1, 0, 0}, 90};
    require_near(q.at_time({0, 1, 0}, 1.0), {0, 0, 1});
}

TEST_CASE("without a rotation, at_time is v + t * translate bit for bit, and nothing moves") {
    aa::Primitive p;
    p.vertices = {{0.1, 0.2, 0.3}};
    CHECK_FALSE(p.moves());
    CHECK_FALSE(p.rotates());
    CHECK(p.at_time(p.vertices[0], 0.37) == p.vertices[0]);
    p.motion_translate = {1.0 / 3.0, 0.7, 0};
    CHECK(p.moves());
    CHECK_FALSE(p.rotates());
    for (double t : {0.0, 0.1, 0.37, 1.0})
        CHECK(p.at_time(p.vertices[0], t) == p.vertices[0] + t * p.motion_translate);
    // A rotation alone moves too.
    aa::Primitive r;
    r.motion_rotate.degrees = 1;
    CHECK(r.moves());
}

TEST_CASE("rotate: defaults, and zero degrees is no rotation") {
    json j = without("/primitives/0/motion/rotate", "axis");
    aa::Scene s = aa::parse_scene(j.dump(), kOrigin);
    CHECK(s.primitives[0].motion_rotate.axis == glm::dvec3(0, 0, 1));
    // translate may be left out when there is a rotation.
    j = without("/primitives/0/motion", "translate");
    s = aa::parse_scene(j.dump(), kOrigin);
    CHECK(s.primitives[0].motion_translate == glm::dvec3(0.0));
    CHECK(s.primitives[0].rotates());
    j = with("/primitives/0/motion/rotate/degrees", 0);
    s = aa::parse_scene(j.dump(), kOrigin);
    CHECK_FALSE(s.primitives[0].rotates());
    CHECK(s.primitives[0].motion_rotate.center == glm::dvec3(0.0)); // forgotten: same text form
}

TEST_CASE("bad motion fields are named in one line") {
    require_bad(with("/primitives/0/motion", json::object()),
                {"primitives[0].motion", "missing", "translate", "rotate"});
    require_bad(with("/primitives/0/motion/rotate", json::array({1, 0, 0})),
                {"primitives[0].motion.rotate", "object"});
    require_bad(with("/primitives/0/motion/rotate/spin", 1),
                {"primitives[0].motion.rotate", "unknown field", "spin"});
    require_bad(without("/primitives/0/motion/rotate", "center"),
                {"primitives[0].motion.rotate", "missing", "center"});
    require_bad(without("/primitives/0/motion/rotate", "degrees"),
                {"primitives[0].motion.rotate", "missing", "degrees"});
    require_bad(with("/primitives/0/motion/rotate/degrees", "90"),
                {"primitives[0].motion.rotate.degrees", "number", "\"90\""});
    require_bad(with("/primitives/0/motion/rotate/degrees", true),
                {"primitives[0].motion.rotate.degrees", "number"});
    require_bad(with("/primitives/0/motion/rotate/center", json::array({1, 1})),
                {"primitives[0].motion.rotate.center", "3"});
    require_bad(with("/primitives/0/motion/rotate/center/1", "y"),
                {"primitives[0].motion.rotate.center[1]", "number"});
    require_bad(with("/primitives/0/motion/rotate/axis", json::array({0, 0, 0})),
                {"primitives[0].motion.rotate.axis", "non-zero"});
    require_bad(with("/primitives/0/motion/rotate/axis", json::array({0, 1e-200, 0})),
                {"primitives[0].motion.rotate.axis", "non-zero"});
    require_bad(with("/primitives/0/motion/rotate/axis", json::array({1e200, 1e200, 0})),
                {"primitives[0].motion.rotate.axis"});
    require_bad(with("/primitives/0/motion/rotate/axis/2", nullptr),
                {"primitives[0].motion.rotate.axis[2]", "number"});
    require_bad(with("/primitives/0/motion/translate", "right"),
                {"primitives[0].motion.translate", "array"});
    // Non-finite numbers, written as text nlohmann cannot hold.
    std::string text = turning_scene().dump();
    const std::string deg = "\"degrees\":90";
    REQUIRE(text.find(deg) != std::string::npos);
    require_bad(std::string(text).replace(text.find(deg), deg.size(), "\"degrees\":1e999"),
                {"primitives[0].motion.rotate.degrees", "finite"});
    const std::string centre = "\"center\":[1,1,0]";
    REQUIRE(text.find(centre) != std::string::npos);
    require_bad(
        std::string(text).replace(text.find(centre), centre.size(), "\"center\":[1,-1e999,0]"),
        {"primitives[0].motion.rotate.center[1]", "finite"});
    require_bad(std::string(text).replace(text.find(centre), centre.size(), "\"center\":[1,NaN,0]"),
                {"primitives[0]"});
}

TEST_CASE("the text form keeps every motion field bit for bit") {
    aa::Scene a = aa::parse_scene(turning_scene().dump(), kOrigin);
    a.primitives[0].motion_rotate.degrees = 1.0 / 3.0;
    a.primitives[0].motion_rotate.center = {0.1, -1e-300, 7e5};
    a.primitives[0].motion_rotate.axis = {0.3, 0.0, -0.9};
    a.primitives[1].motion_rotate = {{4, 4, 0}, {0, 0, 1}, -720.5}; // a turn without translation
    const aa::Scene b = aa::parse_scene(aa::scene_to_json(a).dump(), kOrigin);
    for (std::size_t k = 0; k < a.primitives.size(); ++k) {
        const aa::Primitive &p = a.primitives[k], &q = b.primitives[k];
        INFO("primitive " << k);
        CHECK(p.motion_translate == q.motion_translate);
        CHECK(p.motion_rotate.center == q.motion_rotate.center);
        CHECK(p.motion_rotate.axis == q.motion_rotate.axis);
        CHECK(p.motion_rotate.degrees == q.motion_rotate.degrees);
    }
    // A scene without motion writes no motion field at all.
    aa::Scene still = a;
    for (auto& p : still.primitives)
        p.motion_translate = glm::dvec3(0.0), p.motion_rotate = {};
    CHECK(aa::scene_to_json(still).dump().find("motion") == std::string::npos);
}

TEST_CASE("the range check bounds a turning vertex anywhere on its circle") {
    // A vertex 1e13 units from its centre: at t = 0 and t = 1 (a full turn) it lies next to the
    // view, halfway it lies 2e13 away, beyond kMaxCoordinatePx.
    aa::Scene s = aa::parse_scene(turning_scene().dump(), kOrigin);
    aa::Primitive& p = s.primitives[0];
    p.motion_translate = glm::dvec3(0.0);
    p.motion_rotate = {{1, 1e13, 0}, {0, 0, 1}, 360};
    CHECK_THROWS_AS(aa::check_scene_range(s, kOrigin), BadInput);
    p.motion_rotate = {{1, 1, 0}, {0, 0, 1}, 360}; // a small circle
    CHECK_NOTHROW(aa::check_scene_range(s, kOrigin));
}
