// libFuzzer target: the scene parser on arbitrary bytes (bash run.sh fuzz [seconds]).
//
// Any input must either parse into a scene that keeps the loader's promises, or be refused with
// aa::BadInput carrying one printable line that starts with the origin. Anything else is a
// bug: another exception (uncaught: libFuzzer reports the abort), a crash, a sanitizer report,
// a hang, or one of the abort()s below.
#include "core/errors.h"
#include "scene/scene.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

namespace {

const char* kOrigin = "fuzz.json";

[[noreturn]] void bug(const char* what, const std::string& detail = "") {
    std::fprintf(stderr, "fuzz_scene: %s %s\n", what, detail.substr(0, 300).c_str());
    std::abort();
}

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool unit(const glm::dvec4& c) {
    for (int k = 0; k < 4; ++k)
        if (!(c[k] >= 0.0 && c[k] <= 1.0)) return false;
    return true;
}

// What an accepted scene promises every renderer (scene.h and the README's format).
void check_scene(const aa::Scene& s) {
    if (s.width < 1 || s.width > aa::kMaxImageSize || s.height < 1 ||
        s.height > aa::kMaxImageSize)
        bug("accepted a bad size");
    if (s.primitives.size() > aa::kMaxPrimitives) bug("accepted too many primitives");
    if (!unit(s.background)) bug("accepted a background outside [0,1]");
    const glm::dmat4 m = s.projection.matrix();
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r]) || !std::isfinite(s.modelview[c][r]))
                bug("accepted a non-finite matrix");
    for (const aa::Primitive& p : s.primitives) {
        const std::size_t want = p.type == aa::PrimitiveType::Triangle ? 3
                                 : p.type == aa::PrimitiveType::Line   ? 2
                                                                       : 1;
        if (p.vertices.size() != want) bug("wrong vertex count");
        for (const auto& v : p.vertices)
            if (!finite(v)) bug("accepted a non-finite vertex");
        if (!finite(p.motion_translate)) bug("accepted a non-finite motion");
        if (!finite(p.motion_rotate.center) || !finite(p.motion_rotate.axis) ||
            !std::isfinite(p.motion_rotate.degrees) || p.motion_rotate.axis == glm::dvec3(0.0))
            bug("accepted a bad rotation");
        if (!unit(p.color)) bug("accepted a colour outside [0,1]");
        if (!(p.width > 0 && p.width <= 1024 && p.size > 0 && p.size <= 1024))
            bug("accepted a bad width or size");
    }
}

bool same(const aa::Scene& a, const aa::Scene& b) {
    if (a.name != b.name || a.width != b.width || a.height != b.height ||
        a.background != b.background || a.projection.kind != b.projection.kind ||
        a.projection.matrix() != b.projection.matrix() || a.modelview != b.modelview ||
        a.depth_test != b.depth_test || a.primitives.size() != b.primitives.size())
        return false;
    for (std::size_t k = 0; k < a.primitives.size(); ++k) {
        const aa::Primitive &p = a.primitives[k], &q = b.primitives[k];
        if (p.type != q.type || p.vertices != q.vertices || p.color != q.color ||
            p.motion_translate != q.motion_translate || p.width != q.width || p.size != q.size ||
            p.motion_rotate.center != q.motion_rotate.center ||
            p.motion_rotate.axis != q.motion_rotate.axis ||
            p.motion_rotate.degrees != q.motion_rotate.degrees)
            return false;
    }
    return true;
}

void check_message(const std::string& msg) {
    if (msg.rfind(std::string(kOrigin) + ": ", 0) != 0) bug("message lacks the origin:", msg);
    if (msg.size() > 600) bug("message too long:", msg);
    for (unsigned char c : msg)
        if (c < 0x20 || c >= 0x7f) bug("message not one printable line:", msg);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    aa::Scene scene;
    try {
        scene = aa::parse_scene(text, kOrigin);
    } catch (const aa::BadInput& e) {
        check_message(e.what());
        return 0;
    }
    check_scene(scene);
    // What the loader accepted, written back and read again, is the same scene.
    try {
        const aa::Scene again = aa::parse_scene(aa::scene_to_json(scene).dump(), "again.json");
        if (!same(scene, again)) bug("round trip changed the scene");
    } catch (const aa::BadInput& e) {
        bug("round trip refused:", e.what());
    }
    return 0;
}
