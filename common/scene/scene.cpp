#include "scene/scene.h"

#include "core/errors.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

namespace aa {
using nlohmann::json;

glm::dmat4 Projection::matrix() const {
    return kind == Kind::Ortho ? glm::ortho(left, right, bottom, top, near, far)
                               : glm::frustum(left, right, bottom, top, near, far);
}

glm::dvec3 Primitive::rotated(const glm::dvec3& v, double t) const {
    const double angle = glm::radians(t * motion_rotate.degrees);
    if (angle == 0.0) return v; // t = 0 leaves every vertex exactly where the file put it
    // Rodrigues' formula about the unit axis k through the centre.
    const glm::dvec3 k = glm::normalize(motion_rotate.axis);
    const glm::dvec3 r = v - motion_rotate.center;
    const double c = std::cos(angle), s = std::sin(angle);
    return motion_rotate.center + r * c + glm::cross(k, r) * s + k * (glm::dot(k, r) * (1.0 - c));
}

bool Scene::has_motion() const {
    for (const auto& p : primitives)
        if (p.moves()) return true;
    return false;
}

namespace {

// Nesting allowed in a scene file. Real scenes need 4 levels (primitives[].vertices[][]); the
// limit only exists so hostile files cannot make the tree deep enough to hurt.
constexpr std::size_t kMaxDepth = 64;
// Largest scene file read. 10^6 primitives written at full precision take about 250 MB; the
// cap keeps /dev/zero or a wrong file from exhausting memory.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(1) << 30;

// A key or string from the file, quoted for a message: 'name'.
// (Built by appending: GCC 12 warns falsely, -Wrestrict, on "literal" + std::string&&.)
std::string in_quotes(const std::string& text) {
    std::string out = "'";
    out += one_line(text, 40);
    out += '\'';
    return out;
}

// Reads fields of a JSON document and turns every problem into one BadInput line that names
// the source and the path of the field ("scene.json: primitives[2].vertices[1][0]: ...").
class Reader {
  public:
    explicit Reader(std::string origin) : origin_(std::move(origin)) {}

    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw BadInput(one_line(origin_, 300) + ": " + (where.empty() ? "" : where + ": ") + what);
    }

    // A value for a message: ASCII JSON (strings escaped, invalid UTF-8 replaced), shortened.
    static std::string shown(const json& v) {
        std::string s = v.dump(-1, ' ', true, json::error_handler_t::replace);
        return s.size() > 40 ? s.substr(0, 37) + "..." : s;
    }

    const json& field(const json& obj, const std::string& where, const char* key) const {
        auto it = obj.find(key);
        if (it == obj.end()) fail(where, std::string("missing field ") + in_quotes(key));
        return *it;
    }

    void expect_object(const json& v, const std::string& where) const {
        if (!v.is_object()) fail(where, "expected an object, got " + shown(v));
    }

    double number(const json& v, const std::string& where) const {
        if (!v.is_number()) fail(where, "expected a number, got " + shown(v));
        double d = v.get<double>();
        if (!std::isfinite(d)) fail(where, "expected a finite number");
        return d;
    }

    double number_in(const json& v, const std::string& where, double lo, double hi) const {
        double d = number(v, where);
        if (d < lo || d > hi) {
            std::ostringstream s;
            s << "expected a number in [" << lo << ", " << hi << "], got " << shown(v);
            fail(where, s.str());
        }
        return d;
    }

    int size(const json& v, const std::string& where) const {
        if (!v.is_number_integer()) // true for signed and unsigned integers alike
            fail(where, "expected a whole number of pixels, got " + shown(v));
        // Compare in the type the value has: an unsigned above INT64_MAX must not wrap around.
        const bool ok = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() >= 1 && v.get<std::uint64_t>() <= kMaxImageSize
                            : v.get<std::int64_t>() >= 1 && v.get<std::int64_t>() <= kMaxImageSize;
        if (!ok)
            fail(where,
                 "expected 1.." + std::to_string(kMaxImageSize) + " pixels, got " + shown(v));
        return static_cast<int>(v.get<std::int64_t>());
    }

    const json& array(const json& v, const std::string& where, std::size_t n) const {
        if (!v.is_array())
            fail(where, "expected an array of " + std::to_string(n) + ", got " + shown(v));
        if (v.size() != n)
            fail(where,
                 "expected " + std::to_string(n) + " elements, got " + std::to_string(v.size()));
        return v;
    }

    glm::dvec4 color(const json& v, const std::string& where) const {
        array(v, where, 4);
        glm::dvec4 c;
        for (int k = 0; k < 4; ++k)
            c[k] = number_in(v[k], where + "[" + std::to_string(k) + "]", 0.0, 1.0);
        return c;
    }

    glm::dvec3 vec3(const json& v, const std::string& where) const {
        array(v, where, 3);
        glm::dvec3 p;
        for (int k = 0; k < 3; ++k)
            p[k] = number(v[k], where + "[" + std::to_string(k) + "]");
        return p;
    }

    void only_keys(const json& obj, const std::string& where,
                   std::initializer_list<const char*> keys) const {
        for (auto it = obj.begin(); it != obj.end(); ++it) {
            bool known = false;
            for (const char* k : keys)
                known = known || it.key() == k;
            if (!known) fail(where, "unknown field " + in_quotes(it.key()));
        }
    }

  private:
    std::string origin_;
};

Projection read_projection(const Reader& r, const json& v, const std::string& where) {
    r.expect_object(v, where);
    if (v.size() != 1) r.fail(where, "expected exactly one of 'ortho' or 'frustum'");
    Projection p;
    std::string key = v.begin().key();
    if (key == "ortho")
        p.kind = Projection::Kind::Ortho;
    else if (key == "frustum")
        p.kind = Projection::Kind::Frustum;
    else
        r.fail(where, "unknown projection " + in_quotes(key) + " (expected 'ortho' or 'frustum')");
    std::string w = where + "." + key;
    const json& a = r.array(v.begin().value(), w, 6);
    double* out[6] = {&p.left, &p.right, &p.bottom, &p.top, &p.near, &p.far};
    for (int k = 0; k < 6; ++k)
        *out[k] = r.number(a[k], w + "[" + std::to_string(k) + "]");
    if (p.left == p.right) r.fail(w, "left and right are equal");
    if (p.bottom == p.top) r.fail(w, "bottom and top are equal");
    if (p.near == p.far) r.fail(w, "near and far are equal");
    if (p.kind == Projection::Kind::Frustum && (p.near <= 0 || p.far <= 0))
        r.fail(w, "frustum near and far must be positive");
    // Finite but extreme bounds (1e308) can still overflow the matrix into inf or NaN.
    const glm::dmat4 m = p.matrix();
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
            if (!std::isfinite(m[c][k])) r.fail(w, "the bounds overflow the projection matrix");
    return p;
}

// "motion": {"translate": [dx, dy, dz], "rotate": {"center": [..], "axis": [..], "degrees": a}}
// with at least one of the two; axis defaults to [0, 0, 1] (a turn in the xy plane).
void read_motion(const Reader& r, const json& m, const std::string& where, Primitive& p) {
    r.expect_object(m, where);
    r.only_keys(m, where, {"translate", "rotate"});
    if (!m.contains("translate") && !m.contains("rotate"))
        r.fail(where, "missing field 'translate' or 'rotate' (one of them at least)");
    if (m.contains("translate")) p.motion_translate = r.vec3(m["translate"], where + ".translate");
    if (!m.contains("rotate")) return;
    const json& rot = m["rotate"];
    const std::string w = where + ".rotate";
    r.expect_object(rot, w);
    r.only_keys(rot, w, {"center", "axis", "degrees"});
    p.motion_rotate.center = r.vec3(r.field(rot, w, "center"), w + ".center");
    if (rot.contains("axis")) {
        p.motion_rotate.axis = r.vec3(rot["axis"], w + ".axis");
        const double len = glm::length(p.motion_rotate.axis);
        // A tiny axis is only a direction; its length must survive squaring (1e-200 would not).
        if (!(len > 1e-100 && len < 1e100))
            r.fail(w + ".axis", "expected a non-zero direction (length in 1e-100..1e100), got " +
                                    Reader::shown(rot["axis"]));
    }
    p.motion_rotate.degrees = r.number(r.field(rot, w, "degrees"), w + ".degrees");
    // No turn at all: the rest is forgotten, so that the scene's text form says the same.
    if (p.motion_rotate.degrees == 0.0) p.motion_rotate = {};
}

LineCap read_caps(const Reader& r, const json& v, const std::string& where) {
    for (LineCap c : {LineCap::Butt, LineCap::Square, LineCap::Round})
        if (v.is_string() && v.get<std::string>() == cap_name(c)) return c;
    r.fail(where, "expected \"butt\", \"square\" or \"round\", got " + Reader::shown(v));
}

Primitive read_primitive(const Reader& r, const json& v, const std::string& where) {
    r.expect_object(v, where);
    const json& type = r.field(v, where, "type");
    if (!type.is_string()) r.fail(where + ".type", "expected a string, got " + Reader::shown(type));
    Primitive p;
    const std::string t = type.get<std::string>();
    // Said before the unknown-field check, so that the message says why.
    if (t != "line" && v.contains("caps"))
        r.fail(where + ".caps", "caps apply to lines only, not to a " + t);
    if (t == "triangle") {
        r.only_keys(v, where, {"type", "vertices", "color", "motion", "name", "comment"});
        p.type = PrimitiveType::Triangle;
        const json& vs = r.array(r.field(v, where, "vertices"), where + ".vertices", 3);
        for (int k = 0; k < 3; ++k)
            p.vertices.push_back(r.vec3(vs[k], where + ".vertices[" + std::to_string(k) + "]"));
    } else if (t == "line") {
        r.only_keys(v, where,
                    {"type", "vertices", "width", "caps", "color", "motion", "name", "comment"});
        p.type = PrimitiveType::Line;
        const json& vs = r.array(r.field(v, where, "vertices"), where + ".vertices", 2);
        for (int k = 0; k < 2; ++k)
            p.vertices.push_back(r.vec3(vs[k], where + ".vertices[" + std::to_string(k) + "]"));
        if (v.contains("width")) p.width = r.number_in(v["width"], where + ".width", 1e-6, 1024);
        if (v.contains("caps")) p.caps = read_caps(r, v["caps"], where + ".caps");
    } else if (t == "point") {
        r.only_keys(v, where, {"type", "position", "size", "color", "motion", "name", "comment"});
        p.type = PrimitiveType::Point;
        p.vertices.push_back(r.vec3(r.field(v, where, "position"), where + ".position"));
        if (v.contains("size")) p.size = r.number_in(v["size"], where + ".size", 1e-6, 1024);
    } else {
        r.fail(where + ".type",
               "unknown primitive type " + in_quotes(t) + " (expected triangle, line or point)");
    }
    p.color = r.color(r.field(v, where, "color"), where + ".color");
    // A label for the user, as at scene level; `comment` may hold anything and is ignored.
    if (v.contains("name") && !v["name"].is_string())
        r.fail(where + ".name", "expected a string, got " + Reader::shown(v["name"]));
    if (v.contains("motion")) read_motion(r, v["motion"], where + ".motion", p);
    return p;
}

// The whole scene. `converted`, when given, holds the primitives the parser already read one by
// one (their places in j["primitives"] are then nulls); otherwise they are read from j.
Scene read_scene(const Reader& r, const json& j, std::vector<Primitive>* converted) {
    r.expect_object(j, "");
    r.only_keys(j, "",
                {"name", "width", "height", "background", "projection", "modelview", "depth_test",
                 "primitives", "comment"});
    Scene s;
    if (j.contains("name")) {
        if (!j["name"].is_string())
            r.fail("name", "expected a string, got " + Reader::shown(j["name"]));
        s.name = j["name"].get<std::string>();
    }
    s.width = r.size(r.field(j, "", "width"), "width");
    s.height = r.size(r.field(j, "", "height"), "height");
    if (j.contains("background")) s.background = r.color(j["background"], "background");
    s.projection = read_projection(r, r.field(j, "", "projection"), "projection");
    if (j.contains("modelview")) {
        const json& m = r.array(j["modelview"], "modelview", 16);
        for (int k = 0; k < 16; ++k) // column-major, as glLoadMatrix reads it
            s.modelview[k / 4][k % 4] = r.number(m[k], "modelview[" + std::to_string(k) + "]");
    }
    if (j.contains("depth_test")) {
        if (!j["depth_test"].is_boolean())
            r.fail("depth_test", "expected true or false, got " + Reader::shown(j["depth_test"]));
        s.depth_test = j["depth_test"].get<bool>();
    }
    const json& prims = r.field(j, "", "primitives");
    if (!prims.is_array()) r.fail("primitives", "expected an array, got " + Reader::shown(prims));
    if (prims.size() > kMaxPrimitives)
        r.fail("primitives", "more than " + std::to_string(kMaxPrimitives) + " primitives");
    if (converted && converted->size() == prims.size()) {
        s.primitives = std::move(*converted);
    } else {
        s.primitives.reserve(prims.size());
        for (std::size_t k = 0; k < prims.size(); ++k)
            s.primitives.push_back(
                read_primitive(r, prims[k], "primitives[" + std::to_string(k) + "]"));
    }
    return s;
}

} // namespace

Scene scene_from_json(const json& j, const std::string& origin) {
    return read_scene(Reader(origin), j, nullptr);
}

namespace {

// Builds the document from nlohmann's SAX events while tracking where the parser is
// ("primitives[3].color[1]"), so that what the parser itself detects (syntax errors, numbers
// that overflow to infinity, nesting, too many primitives) is reported with the field path.
//
// Why not json::parse with a callback: nlohmann's callback parser rescans the enclosing array
// after every element it closes, which makes 10^6 primitives take hours; and its parse errors
// know only line and column. The SAX parser is iterative, so depth costs no stack either.
class TrackingBuilder : public nlohmann::json_sax<json> {
  public:
    TrackingBuilder(json& root, const Reader& reader) : root_(root), reader_(reader) {}

    // Set when a callback refused the input: the message after the origin.
    const std::string& error() const { return error_; }
    // The elements of the top-level "primitives" array, read as they were parsed.
    std::vector<Primitive>& primitives() { return primitives_; }

    bool null() override { return add(nullptr); }
    bool boolean(bool v) override { return add(v); }
    bool number_integer(number_integer_t v) override { return add(v); }
    bool number_unsigned(number_unsigned_t v) override { return add(v); }
    bool number_float(number_float_t v, const string_t&) override { return add(v); }
    bool string(string_t& v) override { return add(std::move(v)); }
    bool binary(binary_t& v) override { return add(json::binary(std::move(v))); }

    bool start_object(std::size_t) override { return open(json::value_t::object, false); }
    bool start_array(std::size_t) override { return open(json::value_t::array, true); }
    bool key(string_t& k) override {
        frames_.back().key = k;
        slot_ = &(*open_.back())[k]; // a std::map node: stays valid while the object grows
        return true;
    }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }

    bool parse_error(std::size_t, const std::string&, const json::exception& e) override {
        // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 9: ...".
        std::string what = e.what();
        const auto tag_end = what.find("] ");
        if (tag_end != std::string::npos) what = what.substr(tag_end + 2);
        if (e.id == 406) // out_of_range.406: a float that overflows, e.g. 1e999
            return refuse("number out of range (expected a finite number): " + one_line(what, 80));
        return refuse("malformed JSON: " + one_line(what, 160));
    }

  private:
    struct Frame {
        bool array;
        std::size_t index = 0; // arrays: elements completed so far = index of the next one
        std::string key;       // objects: the latest key
    };

    std::string path() const {
        std::string p;
        for (const Frame& f : frames_) {
            if (f.array) {
                p += '[';
                p += std::to_string(f.index);
                p += ']';
            } else if (!f.key.empty()) {
                if (!p.empty()) p += '.';
                p += one_line(f.key, 40);
            }
        }
        // Deep paths are shortened in the middle: the start and the innermost field matter.
        return p.size() > 160 ? p.substr(0, 60) + "..." + p.substr(p.size() - 90) : p;
    }

    bool refuse(const std::string& what) {
        const std::string where = path();
        error_ = (where.empty() ? "" : where + ": ") + what;
        return false; // stops the parser
    }

    // Places a finished value where the parser is, and returns it.
    json* place(json&& v) {
        if (open_.empty()) {
            root_ = std::move(v);
            return &root_;
        }
        json& parent = *open_.back();
        if (parent.is_array()) {
            parent.push_back(std::move(v));
            return &parent.back(); // valid until the parent grows, i.e. while this is open
        }
        *slot_ = std::move(v);
        return slot_;
    }

    template <class V> bool add(V&& v) {
        place(json(std::forward<V>(v)));
        return completed();
    }

    bool open(json::value_t type, bool array) {
        if (frames_.size() >= kMaxDepth)
            return refuse("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
        if (array && in_primitives_field()) primitives_.clear(); // a repeated key: last one wins
        open_.push_back(place(json(type)));
        frames_.push_back(Frame{array, 0, {}});
        return true;
    }

    bool close() {
        open_.pop_back();
        frames_.pop_back();
        return completed();
    }

    // True when the parser is right inside the root object's "primitives" member.
    bool in_primitives_field() const {
        return frames_.size() == 1 && !frames_[0].array && frames_[0].key == "primitives";
    }

    // One more element finished in the enclosing array. Elements of "primitives" are read into
    // Primitives at once and dropped from the document: a million of them as JSON would need
    // about 600 MB, as Primitives a quarter of that. The limit is checked here too, so an
    // oversized file is refused before it is all read.
    bool completed() {
        if (frames_.empty() || !frames_.back().array) return true;
        const std::size_t n = ++frames_.back().index;
        if (frames_.size() != 2 || frames_[0].array || frames_[0].key != "primitives") return true;
        if (n > kMaxPrimitives) {
            frames_.pop_back(); // name the field itself, not its element
            return refuse("more than " + std::to_string(kMaxPrimitives) + " primitives");
        }
        json& element = open_.back()->back();
        // Throws BadInput naming primitives[n-1]; nlohmann's parser lets it pass unharmed.
        primitives_.push_back(
            read_primitive(reader_, element, "primitives[" + std::to_string(n - 1) + "]"));
        element = nullptr;
        return true;
    }

    json& root_;
    const Reader& reader_;
    std::vector<Primitive> primitives_;
    std::vector<json*> open_;   // the containers being filled, outermost first
    std::vector<Frame> frames_; // where the parser is in each of them
    json* slot_ = nullptr;      // the object member the next value goes to
    std::string error_;
};

} // namespace

Scene parse_scene(const std::string& text, const std::string& origin) {
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
        throw BadInput(one_line(origin, 300) + ": empty file (expected a JSON object)");
    const Reader reader(origin);
    json j;
    TrackingBuilder builder(j, reader);
    const bool ok = json::sax_parse(text, &builder, json::input_format_t::json, /*strict=*/true);
    if (!ok) {
        const std::string& what = builder.error();
        reader.fail("", what.empty() ? "malformed JSON" : what);
    }
    return read_scene(reader, j, &builder.primitives());
}

void check_scene_range(const Scene& s, const std::string& origin) {
    const glm::dmat4 mvp = s.projection.matrix() * s.modelview;
    const glm::dvec4 px_per_unit(0.5 * s.width, 0.5 * s.height, 0.5 * std::max(s.width, s.height),
                                 0.5 * std::max(s.width, s.height));
    // How far the vertex v of p reaches over the shutter, at its start or end (`at`): for a
    // turning one, anywhere on the ball of radius |v - centre| about the centre, moved along the
    // translation: |row . (centre, 1)| + radius |row.xyz| bounds each clip coordinate there.
    const glm::dmat4 rows = glm::transpose(mvp);
    auto reach_of = [&](const Primitive& p, const glm::dvec3& v, const glm::dvec3& at) {
        glm::dvec4 c = glm::abs(mvp * glm::dvec4(at, 1.0));
        if (p.rotates()) {
            const double radius = glm::length(v - p.motion_rotate.center);
            const glm::dvec3 centre =
                p.motion_rotate.center + (at == v ? glm::dvec3(0.0) : p.motion_translate);
            for (int k = 0; k < 4; ++k)
                c[k] = std::abs(glm::dot(rows[k], glm::dvec4(centre, 1.0))) +
                       radius * glm::length(glm::dvec3(rows[k]));
        }
        c *= px_per_unit;
        return std::max(std::max(c.x, c.y), std::max(c.z, c.w));
    };
    for (std::size_t k = 0; k < s.primitives.size(); ++k) {
        const Primitive& p = s.primitives[k];
        for (std::size_t i = 0; i < p.vertices.size(); ++i)
            for (const glm::dvec3& at : {p.vertices[i], p.vertices[i] + p.motion_translate}) {
                const double reach = reach_of(p, p.vertices[i], at);
                if (reach <= kMaxCoordinatePx) continue; // (false for NaN: refused too)
                std::string where = "primitives[" + std::to_string(k) + "]";
                where += p.type == PrimitiveType::Point ? std::string(".position")
                                                        : ".vertices[" + std::to_string(i) + "]";
                char what[160];
                std::snprintf(what, sizeof what,
                              "lies %.3g window pixels from the view%s; at most %.0e is drawn "
                              "exactly",
                              reach, at == p.vertices[i] ? "" : " at the end of its motion",
                              kMaxCoordinatePx);
                throw BadInput(one_line(origin, 300) + ": " + where + ": " + what);
            }
    }
}

Scene load_scene(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    const std::string name = path.string();
    std::error_code ec;
    if (fs::is_directory(path, ec))
        throw BadInput(one_line(name, 300) + ": is a folder, not a scene file");
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int err = errno;
        // "/etc/passwd/x.json" fails with ENOTDIR: for the user it is a missing file too.
        const bool missing = !fs::exists(path, ec) || err == ENOENT || err == ENOTDIR;
        throw BadInput(one_line(name, 300) + ": cannot read scene file: " +
                       (missing ? std::string("no such file") : std::string(std::strerror(err))));
    }
    std::string text;
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, std::size_t(in.gcount()));
        if (text.size() > kMaxFileBytes)
            throw BadInput(one_line(name, 300) + ": scene file larger than " +
                           std::to_string(kMaxFileBytes >> 20) + " MiB");
    }
    if (in.bad()) throw BadInput(one_line(name, 300) + ": cannot read scene file: read error");
    Scene s = parse_scene(text, name);
    check_scene_range(s, name);
    if (!s.name.empty() && s.name == "scene") s.name = path.stem().string();
    return s;
}

const char* cap_name(LineCap c) {
    switch (c) {
    case LineCap::Butt:
        return "butt";
    case LineCap::Square:
        return "square";
    case LineCap::Round:
        return "round";
    }
    return "butt";
}

json scene_to_json(const Scene& s) {
    auto v3 = [](const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); };
    auto v4 = [](const glm::dvec4& v) { return json::array({v.x, v.y, v.z, v.w}); };
    json j;
    j["name"] = s.name;
    j["width"] = s.width;
    j["height"] = s.height;
    j["background"] = v4(s.background);
    const auto& p = s.projection;
    j["projection"][p.kind == Projection::Kind::Ortho ? "ortho" : "frustum"] =
        json::array({p.left, p.right, p.bottom, p.top, p.near, p.far});
    if (s.modelview != glm::dmat4(1.0)) {
        json m = json::array();
        for (int k = 0; k < 16; ++k)
            m.push_back(s.modelview[k / 4][k % 4]);
        j["modelview"] = m;
    }
    if (s.depth_test) j["depth_test"] = true;
    json prims = json::array();
    for (const auto& q : s.primitives) {
        json o;
        switch (q.type) {
        case PrimitiveType::Triangle:
            o["type"] = "triangle";
            o["vertices"] = json::array({v3(q.vertices[0]), v3(q.vertices[1]), v3(q.vertices[2])});
            break;
        case PrimitiveType::Line:
            o["type"] = "line";
            o["vertices"] = json::array({v3(q.vertices[0]), v3(q.vertices[1])});
            o["width"] = q.width;
            if (q.caps != LineCap::Butt) o["caps"] = cap_name(q.caps);
            break;
        case PrimitiveType::Point:
            o["type"] = "point";
            o["position"] = v3(q.vertices[0]);
            o["size"] = q.size;
            break;
        }
        o["color"] = v4(q.color);
        if (q.motion_translate != glm::dvec3(0.0))
            o["motion"]["translate"] = v3(q.motion_translate);
        if (q.rotates())
            o["motion"]["rotate"] = {{"center", v3(q.motion_rotate.center)},
                                     {"axis", v3(q.motion_rotate.axis)},
                                     {"degrees", q.motion_rotate.degrees}};
        prims.push_back(o);
    }
    j["primitives"] = prims;
    return j;
}

} // namespace aa
