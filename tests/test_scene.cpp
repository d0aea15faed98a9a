// The scene loader on good and hostile input (common/scene/scene.cpp).
//
// Every rejection must be an aa::BadInput whose message is ONE printable line that starts with
// the origin and names the offending field path, so a user can find the spot in the file. The
// checks here are exact about what the message must contain (the path and a word that says what
// is wrong), not about its full wording.
#include "core/errors.h"
#include "scene/builtin.h"
#include "scene/scene.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

using aa::BadInput;
using nlohmann::json;
namespace fs = std::filesystem;
using namespace std::string_literals;

namespace {

const std::string kOrigin = "t.json";

// A small valid scene with one primitive of each kind; the tests below break one field at a time.
json good_scene() {
    return json::parse(R"({
        "name": "good", "width": 32, "height": 24, "background": [0, 0, 0, 1],
        "projection": {"ortho": [0, 32, 0, 24, -1, 1]},
        "modelview": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1],
        "depth_test": false,
        "comment": "free text",
        "primitives": [
            {"type": "triangle", "vertices": [[1,1,0],[30,2,0],[10,20,0]], "color": [1,0,0,1]},
            {"type": "line", "vertices": [[0,0,0],[32,24,0]], "width": 2, "color": [0,1,0,1],
             "motion": {"translate": [1, 0, 0]}},
            {"type": "point", "position": [16,12,0], "size": 4, "color": [0,0,1,0.5]}
        ]})");
}

// The message of the BadInput that parsing `text` throws ("" if it throws none).
std::string error_of(const std::string& text) {
    try {
        aa::parse_scene(text, kOrigin);
    } catch (const BadInput& e) {
        return e.what();
    }
    return "";
}

// One printable line: no control bytes (a newline would break the one-line rule) and nothing
// outside ASCII (raw bytes copied from a non-UTF-8 file would garble the terminal), and short
// enough to read: 300 characters (the longest legitimate message is about 150).
void require_one_printable_line(const std::string& msg) {
    INFO("message: " << msg);
    REQUIRE(msg.size() <= 300);
    for (unsigned char c : msg)
        REQUIRE((c >= 0x20 && c < 0x7f));
}

// Parsing `text` must fail with a one-line BadInput starting with the origin and containing
// every word in `words` (the field path first, then what is wrong).
void require_bad(const std::string& text, std::initializer_list<std::string> words) {
    const std::string msg = error_of(text);
    INFO("input: " << (text.size() > 200 ? text.substr(0, 200) + "..." : text));
    INFO("message: " << msg);
    REQUIRE(!msg.empty());
    REQUIRE(msg.rfind(kOrigin + ": ", 0) == 0);
    for (const std::string& w : words)
        CHECK_THAT(msg, Catch::Matchers::Contains(w));
    require_one_printable_line(msg);
}

void require_bad(const json& j, std::initializer_list<std::string> words) {
    require_bad(j.dump(), words);
}
void require_bad(const char* text, std::initializer_list<std::string> words) {
    require_bad(std::string(text), words);
}

// Replaces the value at a JSON pointer of the good scene (e.g. "/primitives/0/color/1").
json with(const std::string& pointer, const json& value) {
    json j = good_scene();
    j[json::json_pointer(pointer)] = value;
    return j;
}

json without(const std::string& parent, const std::string& key) {
    json j = good_scene();
    j[json::json_pointer(parent)].erase(key);
    return j;
}

// The good scene's compact text (keys sorted) with its first occurrence of `what` (e.g.
// "\"width\":32") replaced literally: for text nlohmann cannot hold (1e999, bad UTF-8) or would
// normalise.
std::string replaced(const std::string& what, const std::string& by) {
    std::string s = good_scene().dump();
    auto pos = s.find(what);
    REQUIRE(pos != std::string::npos);
    return s.replace(pos, what.size(), by);
}

void require_equal(const aa::Scene& a, const aa::Scene& b) {
    REQUIRE(a.name == b.name);
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    REQUIRE(a.background == b.background);
    REQUIRE(a.projection.kind == b.projection.kind);
    REQUIRE(a.projection.left == b.projection.left);
    REQUIRE(a.projection.right == b.projection.right);
    REQUIRE(a.projection.bottom == b.projection.bottom);
    REQUIRE(a.projection.top == b.projection.top);
    REQUIRE(a.projection.near == b.projection.near);
    REQUIRE(a.projection.far == b.projection.far);
    REQUIRE(a.modelview == b.modelview);
    REQUIRE(a.depth_test == b.depth_test);
    REQUIRE(a.primitives.size() == b.primitives.size());
    for (std::size_t k = 0; k < a.primitives.size(); ++k) {
        INFO("primitive " << k);
        const aa::Primitive &p = a.primitives[k], &q = b.primitives[k];
        REQUIRE(p.type == q.type);
        REQUIRE(p.vertices == q.vertices);
        REQUIRE(p.color == q.color);
        REQUIRE(p.motion_translate == q.motion_translate);
        if (p.type == aa::PrimitiveType::Line) REQUIRE(p.width == q.width);
        REQUIRE(p.caps == q.caps);
        if (p.type == aa::PrimitiveType::Point) REQUIRE(p.size == q.size);
    }
}

// `n` minimal point primitives, as text (building a json DOM of 10^6 elements would take far
// longer than the parser itself).
std::string scene_with_points(std::size_t n) {
    std::string s = R"({"width":8,"height":8,"projection":{"ortho":[0,8,0,8,-1,1]},"primitives":[)";
    const std::string p = R"({"type":"point","position":[1,1,0],"color":[1,1,1,1]})";
    s.reserve(s.size() + n * (p.size() + 1) + 2);
    for (std::size_t k = 0; k < n; ++k) {
        if (k) s += ',';
        s += p;
    }
    return s + "]}";
}

std::string nested(int depth, char open, char close, const std::string& inner = "1") {
    std::string s;
    for (int k = 0; k < depth; ++k)
        s += open == '{' ? std::string("{\"a\":") : std::string(1, open);
    s += inner;
    for (int k = 0; k < depth; ++k)
        s += close;
    return s;
}

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("aa_test_scene." + std::to_string(::getpid()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name, std::ios::binary) << text;
        return path / name;
    }
};

} // namespace

TEST_CASE("a good scene parses with every field") {
    const aa::Scene s = aa::parse_scene(good_scene().dump(), kOrigin);
    CHECK(s.name == "good");
    CHECK(s.width == 32);
    CHECK(s.height == 24);
    CHECK(s.projection.kind == aa::Projection::Kind::Ortho);
    CHECK(s.projection.right == 32);
    REQUIRE(s.primitives.size() == 3);
    CHECK(s.primitives[0].type == aa::PrimitiveType::Triangle);
    CHECK(s.primitives[0].vertices.size() == 3);
    CHECK(s.primitives[1].type == aa::PrimitiveType::Line);
    CHECK(s.primitives[1].width == 2);
    CHECK(s.primitives[1].moves());
    CHECK(s.primitives[2].type == aa::PrimitiveType::Point);
    CHECK(s.primitives[2].vertices.size() == 1);
    CHECK(s.primitives[2].size == 4);
    CHECK(s.primitives[2].color.a == 0.5);
    CHECK(s.has_motion());
}

TEST_CASE("optional fields take their documented defaults") {
    const aa::Scene s = aa::parse_scene(
        R"({"width":1,"height":1,"projection":{"frustum":[-1,1,-1,1,1,10]},"primitives":[]})",
        kOrigin);
    CHECK(s.background == glm::dvec4(0, 0, 0, 1));
    CHECK(s.modelview == glm::dmat4(1.0));
    CHECK_FALSE(s.depth_test);
    CHECK(s.primitives.empty());
    CHECK(s.projection.kind == aa::Projection::Kind::Frustum);
}

TEST_CASE("every required field, when missing, is named") {
    require_bad(without("", "width"), {"width", "missing"});
    require_bad(without("", "height"), {"height", "missing"});
    require_bad(without("", "projection"), {"projection", "missing"});
    require_bad(without("", "primitives"), {"primitives", "missing"});
    require_bad(without("/primitives/0", "type"), {"primitives[0]", "type", "missing"});
    require_bad(without("/primitives/0", "vertices"), {"primitives[0]", "vertices", "missing"});
    require_bad(without("/primitives/0", "color"), {"primitives[0]", "color", "missing"});
    require_bad(without("/primitives/1", "vertices"), {"primitives[1]", "vertices", "missing"});
    require_bad(without("/primitives/2", "position"), {"primitives[2]", "position", "missing"});
    require_bad(without("/primitives/1/motion", "translate"),
                {"primitives[1].motion", "translate", "missing"});
}

TEST_CASE("wrong types are named with their field path") {
    require_bad(json::array(), {"expected an object"});
    require_bad(json(42), {"expected an object"});
    require_bad(json("scene"), {"expected an object"});
    require_bad(with("/name", 7), {"name", "string"});
    require_bad(with("/width", "32"), {"width"});
    require_bad(with("/width", 32.5), {"width", "32.5"});
    require_bad(with("/width", true), {"width"});
    require_bad(with("/height", nullptr), {"height"});
    require_bad(with("/height", json::array({32})), {"height"});
    require_bad(with("/background", "black"), {"background"});
    require_bad(with("/background", json::array({0, 0, 0})), {"background", "4"});
    require_bad(with("/background/2", "0"), {"background[2]"});
    require_bad(with("/background/3", 1.5), {"background[3]", "1.5"});
    require_bad(with("/background/0", -0.1), {"background[0]", "-0.1"});
    require_bad(with("/projection", json::array({0, 1, 0, 1, -1, 1})), {"projection", "object"});
    require_bad(with("/projection", json::object()), {"projection"});
    require_bad(with("/projection/frustum", json::array({-1, 1, -1, 1, 1, 2})),
                {"projection", "exactly one"});
    require_bad(with("/projection", json{{"perspective", {0, 1, 0, 1, -1, 1}}}),
                {"projection", "perspective"});
    require_bad(with("/projection/ortho", json::array({0, 1, 0, 1, -1})),
                {"projection.ortho", "6"});
    require_bad(with("/projection/ortho/4", "near"), {"projection.ortho[4]"});
    require_bad(with("/projection/ortho", json::array({1, 1, 0, 1, -1, 1})),
                {"projection.ortho", "left and right"});
    require_bad(with("/projection/ortho", json::array({0, 1, 2, 2, -1, 1})),
                {"projection.ortho", "bottom and top"});
    require_bad(with("/projection/ortho", json::array({0, 1, 0, 1, 3, 3})),
                {"projection.ortho", "near and far"});
    require_bad(with("/projection", json{{"frustum", {-1, 1, -1, 1, 0, 10}}}),
                {"projection.frustum", "positive"});
    require_bad(with("/projection", json{{"frustum", {-1, 1, -1, 1, -1, 10}}}),
                {"projection.frustum", "positive"});
    require_bad(with("/modelview", json::array({1, 0, 0})), {"modelview", "16"});
    require_bad(with("/modelview/5", "one"), {"modelview[5]"});
    require_bad(with("/depth_test", "yes"), {"depth_test"});
    require_bad(with("/depth_test", 1), {"depth_test"});
    require_bad(with("/primitives", json::object()), {"primitives", "array"});
    require_bad(with("/primitives", "none"), {"primitives", "array"});
    require_bad(with("/primitives/1", 5), {"primitives[1]", "object"});
    require_bad(with("/primitives/0/type", 3), {"primitives[0].type", "string"});
    require_bad(with("/primitives/0/vertices", json::array({{0, 0, 0}, {1, 1, 0}})),
                {"primitives[0].vertices", "3"});
    require_bad(with("/primitives/0/vertices/2", json::array({1, 2})),
                {"primitives[0].vertices[2]", "3"});
    require_bad(with("/primitives/0/vertices/1/0", "x"), {"primitives[0].vertices[1][0]"});
    require_bad(with("/primitives/1/vertices", json::array({{0, 0, 0}})),
                {"primitives[1].vertices", "2"});
    require_bad(with("/primitives/1/width", 0), {"primitives[1].width"});
    require_bad(with("/primitives/1/width", 5000), {"primitives[1].width", "5000"});
    require_bad(with("/primitives/1/width", "thick"), {"primitives[1].width"});
    require_bad(with("/primitives/2/size", -1), {"primitives[2].size", "-1"});
    require_bad(with("/primitives/2/position", 3), {"primitives[2].position"});
    require_bad(with("/primitives/2/color", json::array({1, 1, 1})), {"primitives[2].color", "4"});
    require_bad(with("/primitives/2/color/1", "red"), {"primitives[2].color[1]", "red"});
    require_bad(with("/primitives/2/color/0", 2), {"primitives[2].color[0]"});
    require_bad(with("/primitives/1/motion", json::array({1, 0, 0})),
                {"primitives[1].motion", "object"});
    require_bad(with("/primitives/1/motion/translate/2", nullptr),
                {"primitives[1].motion.translate[2]"});
}

TEST_CASE("unknown primitive types and unknown fields are named") {
    require_bad(with("/primitives/0/type", "quad"), {"primitives[0].type", "quad"});
    require_bad(with("/primitives/2/type", ""), {"primitives[2].type"});
    require_bad(with("/widht", 32), {"unknown field", "widht"});
    require_bad(with("/primitives/0/colour", json::array({1, 1, 1, 1})),
                {"primitives[0]", "unknown field", "colour"});
    // A field valid for another primitive type is still unknown here.
    require_bad(with("/primitives/0/width", 2), {"primitives[0]", "width"});
    require_bad(with("/primitives/2/vertices", json::array({{0, 0, 0}})),
                {"primitives[2]", "vertices"});
    require_bad(with("/primitives/1/motion/rotate", 1), {"primitives[1].motion", "rotate"});
}

TEST_CASE("field names from the file cannot break the one-line rule") {
    // JSON escapes put a newline, a tab and an escape character into names and values; the
    // message must show them escaped.
    require_bad(with("/bad\nkey", 1), {"unknown field"});
    require_bad(with("/projection", json{{"or\ntho", {0, 1, 0, 1, -1, 1}}}), {"projection"});
    require_bad(with("/primitives/0/type", "tri\nangle\x1b[31m"), {"primitives[0].type"});
    require_bad(with("/primitives/0/type\r", 1), {"primitives[0]", "unknown field"});
    // A long value is shortened rather than copied whole into the message.
    require_bad(with("/primitives/0/type", std::string(10000, 'q')), {"primitives[0].type"});
}

TEST_CASE("non-finite numbers: 1e999 and the strings NaN and inf") {
    // JSON has no NaN or infinity literal: 1e999 is the only way a file can hold one, and the
    // strings are what people write instead.
    require_bad(replaced("\"width\":32", "\"width\":1e999"), {"width"});
    require_bad(replaced("\"background\":[0,0,0,1]", "\"background\":[0,0,-1e999,1]"),
                {"background[2]"});
    require_bad(replaced("[[1,1,0],[30,2,0]", "[[1,1,0],[30,2,1e999]"),
                {"primitives[0].vertices[1][2]"});
    require_bad(replaced("\"ortho\":[0,32", "\"ortho\":[0,1E400"), {"projection.ortho[1]"});
    require_bad(replaced("\"size\":4", "\"size\":-1e999"), {"primitives[2].size"});
    require_bad(with("/primitives/0/vertices/0/0", "NaN"), {"primitives[0].vertices[0][0]", "NaN"});
    require_bad(with("/primitives/0/vertices/0/1", "inf"), {"primitives[0].vertices[0][1]", "inf"});
    require_bad(with("/primitives/0/color/0", "Infinity"), {"primitives[0].color[0]"});
    require_bad(with("/modelview/0", "-inf"), {"modelview[0]"});
    // Literals that some JSON writers emit are malformed JSON, named with where they occur.
    require_bad(replaced("\"width\":32", "\"width\":NaN"), {"width", "malformed"});
    require_bad(replaced("\"height\":24", "\"height\":Infinity"), {"height", "malformed"});
    // A json built in code can hold a NaN; scene_from_json must still refuse it.
    json j = with("/primitives/0/vertices/2/1", std::numeric_limits<double>::quiet_NaN());
    try {
        aa::scene_from_json(j, kOrigin);
        FAIL("a NaN vertex was accepted");
    } catch (const BadInput& e) {
        CHECK_THAT(e.what(), Catch::Matchers::Contains("primitives[0].vertices[2][1]"));
        CHECK_THAT(e.what(), Catch::Matchers::Contains("finite"));
    }
    j = with("/background/1", std::numeric_limits<double>::infinity());
    CHECK_THROWS_AS(aa::scene_from_json(j, kOrigin), BadInput);
}

TEST_CASE("sizes: 0, -1, beyond the limit, and huge integers") {
    for (long long bad : {0LL, -1LL, -16384LL, 16385LL, 2147483648LL, 4294967297LL}) {
        INFO(bad);
        require_bad(with("/width", bad), {"width", std::to_string(bad)});
        require_bad(with("/height", bad), {"height", std::to_string(bad)});
    }
    // The largest uint64 must not wrap around into a small or negative number in the message.
    require_bad(with("/width", std::numeric_limits<std::uint64_t>::max()),
                {"width", "18446744073709551615"});
    require_bad(with("/width", std::numeric_limits<std::int64_t>::min()), {"width"});
    // Bigger than any integer type: nlohmann parses it as a double, still not a valid size.
    require_bad(replaced("\"width\":32", "\"width\":123456789012345678901234567890"), {"width"});
    require_bad(replaced("\"width\":32", "\"width\":32.0"), {"width"});
    // The limits themselves are accepted (parse only: nothing is allocated per pixel here).
    for (int ok : {1, aa::kMaxImageSize}) {
        json j = good_scene();
        j["width"] = ok;
        j["height"] = ok;
        const aa::Scene s = aa::parse_scene(j.dump(), kOrigin);
        CHECK(s.width == ok);
        CHECK(s.height == ok);
    }
}

TEST_CASE("deep nesting is refused without exhausting the stack") {
    // 100 levels in a free-form field: far deeper than any real scene (4 levels).
    require_bad(replaced("\"comment\":\"free text\"", "\"comment\":" + nested(100, '[', ']')),
                {"comment", "nesting"});
    require_bad(replaced("\"comment\":\"free text\"", "\"comment\":" + nested(100, '{', '}')),
                {"comment", "nesting"});
    require_bad(nested(100, '[', ']'), {"nesting"});
    // Deep enough to overflow a recursive parser or destructor (each level costs stack frames).
    require_bad(nested(200000, '[', ']'), {"nesting"});
    require_bad(nested(200000, '{', '}'), {"nesting"});
    // An unterminated deep document: the nesting limit is reached before the end of input.
    require_bad(std::string(200000, '['), {"nesting"});
}

// Hidden from the default run ([.]): about 6 s of CPU and 240 MB (measured); CTest runs it as
// test_scene_limits with the "slow" label, which the sanitizer run leaves out.
TEST_CASE("10^6 primitives are the limit", "[.][slow]") {
    // kMaxPrimitives + 1 is refused naming the field, and early: the parser stops at the
    // limit instead of building the whole document first.
    require_bad(scene_with_points(aa::kMaxPrimitives + 1), {"primitives", "1000000"});
    const aa::Scene s = aa::parse_scene(scene_with_points(aa::kMaxPrimitives), kOrigin);
    CHECK(s.primitives.size() == aa::kMaxPrimitives);
}

TEST_CASE("malformed JSON is named with its position and field") {
    require_bad("", {"empty"});
    require_bad("  \n\t ", {"empty"});
    require_bad("{", {"malformed"});
    require_bad(replaced("\"height\":24", "\"height\":"), {"height", "malformed", "line 1"});
    require_bad(replaced("\"height\":24,", "\"height\":24"), {"malformed"});
    require_bad(good_scene().dump() + " trailing", {"malformed"});
    require_bad(good_scene().dump() + "{}", {"malformed"});
    require_bad(replaced("\"width\":32", "\"width\":0x20"), {"width", "malformed"});
    require_bad(replaced("\"width\":32", "'width':32"), {"malformed"});
    require_bad(replaced("\"width\":32", "\"width\":32 // pixels"), {"malformed"});
    require_bad(replaced("[0,0,0,1]", "[0,0,0,1,]"), {"background", "malformed"});
    require_bad("{\"width\":32,\"he\0ight\":24}"s, {"malformed"});
    // An unterminated long string: the message quotes it but stays short.
    require_bad("{\"name\":\"" + std::string(100000, 'x'), {"name", "malformed"});
}

TEST_CASE("not UTF-8: invalid bytes are refused and never copied raw into the message") {
    require_bad(replaced("\"name\":\"good\"", "\"name\":\"go\xff\xfe od\""), {"name", "UTF-8"});
    require_bad(replaced("\"name\":\"good\"", "\"name\":\"\xc3\x28\""), {"name", "UTF-8"});
    require_bad(replaced("\"name\":\"good\"", "\"name\":\"\xc0\xaf\""), {"name", "UTF-8"});
    require_bad(replaced("\"name\":\"good\"", "\"name\":\"\xed\xa0\x80\""), {"name", "UTF-8"});
    require_bad(replaced("\"type\":\"point\"", "\"type\":\"po\x80int\""), {"primitives[2].type"});
    require_bad(replaced("\"comment\":\"free text\"", "\"comm\xe9nt\":\"x\""), {"UTF-8"});
    require_bad(replaced("\"comment\":\"free text\"", "\"comment\":\xff"),
                {"comment", "malformed"});
    // A lone surrogate escape is valid JSON syntax for an invalid code point.
    require_bad(replaced("\"name\":\"good\"", "\"name\":\"\\ud800\""), {"name", "malformed"});
    // UTF-16 text (what some editors save) is not UTF-8 either.
    require_bad("\xff\xfe{\0}\0"s, {"malformed"});
    // Valid UTF-8 beyond ASCII is fine.
    const aa::Scene s =
        aa::parse_scene(replaced("\"name\":\"good\"", "\"name\":\"gr\xc3\xbc\xc3\x9f\""), kOrigin);
    CHECK(s.name == "gr\xc3\xbc\xc3\x9f");
}

TEST_CASE("load_scene: files, empty files, folders and missing paths") {
    TempDir dir;
    const fs::path good = dir.write("my_scene.json", good_scene().dump(2));
    CHECK(aa::load_scene(good).name == "good");
    // Without a name the file stem names the scene.
    json unnamed = good_scene();
    unnamed.erase("name");
    CHECK(aa::load_scene(dir.write("stem.json", unnamed.dump())).name == "stem");

    auto require_load_bad = [](const fs::path& p, const std::string& word) {
        try {
            aa::load_scene(p);
            FAIL("load_scene accepted " << p);
        } catch (const BadInput& e) {
            const std::string msg = e.what();
            INFO("message: " << msg);
            CHECK_THAT(msg, Catch::Matchers::Contains(p.string()));
            CHECK_THAT(msg, Catch::Matchers::Contains(word));
            require_one_printable_line(msg);
        }
    };
    require_load_bad(dir.write("empty.json", ""), "empty");
    require_load_bad(dir.path, "folder");
    require_load_bad(dir.path / "missing.json", "no such file");
    require_load_bad(dir.path / "missing" / "x.json", "no such file");
    require_load_bad(dir.write("bad.json", "{\"width\": 1e999}"), "width");
    require_load_bad("/etc/passwd/x.json", "x.json");
}

TEST_CASE("round trip: scene_to_json and scene_from_json are inverses") {
    SECTION("the good scene, through text") {
        const aa::Scene a = aa::parse_scene(good_scene().dump(), kOrigin);
        const json j = aa::scene_to_json(a);
        require_equal(aa::parse_scene(j.dump(), kOrigin), a);
        require_equal(aa::scene_from_json(j, kOrigin), a);
        // And json -> scene -> json is stable too.
        CHECK(aa::scene_to_json(aa::scene_from_json(j, kOrigin)) == j);
    }
    SECTION("every built-in scene") {
        for (const std::string& name : aa::builtin_scene_names()) {
            INFO("builtin " << name);
            const aa::Scene a = aa::builtin_scene(name);
            require_equal(aa::parse_scene(aa::scene_to_json(a).dump(), name + ".json"), a);
        }
    }
    SECTION("awkward doubles survive the text form bit for bit") {
        aa::Scene a;
        a.name = "awkward \"quoted\"\n name";
        a.width = 3;
        a.height = 16384;
        a.depth_test = true;
        a.projection = {aa::Projection::Kind::Frustum, -0.1, 0.3, -1e-300, 1e-300, 1e-9, 1e9};
        a.modelview[3][0] = 0.1;
        a.modelview[1][2] = -5e-324; // the smallest subnormal
        aa::Primitive p;
        p.type = aa::PrimitiveType::Triangle;
        p.vertices = {{0.1, 1.0 / 3.0, -0.0}, {1e300, -1e300, 2.0}, {5e-324, 0.7, 1}};
        p.color = {1.0 / 3.0, 0.0, 1.0, 0.999999999999};
        p.motion_translate = {0.0, 0.0, 1e-12};
        a.primitives.push_back(p);
        aa::Primitive q;
        q.type = aa::PrimitiveType::Point;
        q.vertices = {{2, 2, 0}};
        q.size = 1e-6;
        a.primitives.push_back(q);
        aa::Primitive l;
        l.type = aa::PrimitiveType::Line;
        l.vertices = {{2, 2, 0}, {3, 3, 0}};
        l.width = 1024;
        a.primitives.push_back(l);
        require_equal(aa::parse_scene(aa::scene_to_json(a).dump(), kOrigin), a);
    }
}

TEST_CASE("line caps: default butt, the three names, lines only") {
    CHECK(aa::parse_scene(good_scene().dump(), kOrigin).primitives[1].caps == aa::LineCap::Butt);
    for (aa::LineCap c : {aa::LineCap::Butt, aa::LineCap::Square, aa::LineCap::Round}) {
        INFO(aa::cap_name(c));
        const aa::Scene s =
            aa::parse_scene(with("/primitives/1/caps", aa::cap_name(c)).dump(), kOrigin);
        CHECK(s.primitives[1].caps == c);
        // Round trip; the text form names the cap only when it is not the default.
        const json j = aa::scene_to_json(s);
        require_equal(aa::scene_from_json(j, kOrigin), s);
        CHECK(j["primitives"][1].contains("caps") == (c != aa::LineCap::Butt));
    }
    require_bad(with("/primitives/1/caps", "rounded"),
                {"primitives[1].caps", "butt", "square", "round", "rounded"});
    require_bad(with("/primitives/1/caps", 1), {"primitives[1].caps", "butt"});
    require_bad(with("/primitives/2/caps", "round"), {"primitives[2].caps", "lines only", "point"});
    require_bad(with("/primitives/0/caps", "butt"),
                {"primitives[0].caps", "lines only", "triangle"});
}
