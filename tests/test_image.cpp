// Image I/O (row order, exact round trips, determinism, bad files), comparison metrics, and the
// imgcompare CLI's exit statuses.
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "image/compare.h"
#include "image/image.h"
#include "image/mask.h"

#include "worker_client.h"

#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <span>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using aa::BadInput;
using aa::Image;

namespace {

// A fresh folder per test case, removed afterwards.
struct TempDir {
    fs::path path;
    TempDir() {
        static int counter = 0;
        path = fs::temp_directory_path() /
               ("aa-test-image-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

std::string file_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

// An opaque black w x h image.
Image black(int w, int h) {
    return Image(w, h, glm::vec4(0, 0, 0, 1));
}

// Deterministic noise, so compressed files have real data to truncate.
Image noise(int w, int h) {
    Image img(w, h);
    std::uint32_t s = 12345;
    for (float& v : img.rgba) {
        s = s * 1664525u + 1013904223u;
        v = float(s >> 24) / 255.0f;
    }
    return img;
}

// The file's pixels as OIIO delivers them, top row first, bypassing aa::read_image.
std::vector<float> raw_top_down(const fs::path& p, int& w, int& h, int& nc) {
    auto in = OIIO::ImageInput::open(p.string());
    REQUIRE(in);
    w = in->spec().width, h = in->spec().height, nc = in->spec().nchannels;
    std::vector<float> data(std::size_t(w) * h * nc);
    REQUIRE(in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, data.data()));
    return data;
}

bool same_bits(std::span<const float> a, std::span<const float> b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Metrics on hand-built images. Every expected number below is computed by hand from the
// definitions in compare.h; 1e-12 only absorbs double rounding.

TEST_CASE("one channel off by 0.5: rmse, mean, max and where it is") {
    const Image ref = black(4, 4);
    Image test = ref;
    test.set(2, 1, {0, 0.5f, 0, 1}); // x = 2, y = 1 (GL, from the bottom), green channel
    const aa::Comparison c = aa::compare_images(test, ref);
    // 16 pixels x 4 channels = 64 values, one of them off by 0.5.
    CHECK(c.all.pixels == 16);
    CHECK(c.all.rmse == Approx(std::sqrt(0.25 / 64)).epsilon(1e-12)); // 0.0625
    CHECK(c.all.mean_abs == Approx(0.5 / 64).epsilon(1e-12));
    CHECK(c.all.max_abs == 0.5);
    CHECK(c.all.psnr == Approx(10 * std::log10(64 / 0.25)).epsilon(1e-12)); // 24.08 dB
    CHECK(c.all.max_x == 2);
    CHECK(c.all.max_y == 1);
    CHECK(c.all.max_channel == 1);
    CHECK(c.all.over_fail == 1);
    CHECK(!c.has_mask);
    CHECK(c.edge.pixels == 0);
    CHECK(c.interior.pixels == 0);
}

TEST_CASE("identical images: zero error, the PSNR sentinel, no worst pixel") {
    const Image a = noise(8, 5);
    const aa::Comparison c = aa::compare_images(a, a);
    CHECK(c.all.rmse == 0);
    CHECK(c.all.max_abs == 0);
    CHECK(c.all.mean_abs == 0);
    CHECK(c.all.psnr == aa::kPsnrIdentical);
    CHECK(c.all.max_x == -1);
    CHECK(c.all.max_channel == -1);
    CHECK(c.all.over_fail == 0);
    // The smallest possible difference stays far from the sentinel (see kPsnrIdentical).
    Image b = a;
    b.rgba[0] = std::nextafter(b.rgba[0], 2.0f);
    CHECK(aa::compare_images(b, a).all.psnr < aa::kPsnrIdentical - 100);
}

TEST_CASE("the edge mask splits pixels into edge and interior") {
    const Image ref = black(4, 4);
    Image test = ref;
    test.set(2, 1, {0, 0.5f, 0, 1});  // an edge pixel
    test.set(3, 3, {0, 0, 0.25f, 1}); // an interior pixel
    std::vector<std::uint8_t> mask(16, 0);
    mask[1 * 4 + 2] = 1; // (2, 1)
    mask[0] = 1;         // (0, 0): equal in both
    const aa::Comparison c = aa::compare_images(test, ref, &mask);
    REQUIRE(c.has_mask);
    CHECK(c.edge.pixels == 2);
    CHECK(c.interior.pixels == 14);
    CHECK(c.edge.max_abs == 0.5);
    CHECK((c.edge.max_x == 2 && c.edge.max_y == 1));
    CHECK(c.edge.rmse == Approx(std::sqrt(0.25 / 8)).epsilon(1e-12));
    CHECK(c.interior.max_abs == 0.25);
    CHECK((c.interior.max_x == 3 && c.interior.max_y == 3 && c.interior.max_channel == 2));
    CHECK(c.interior.rmse == Approx(std::sqrt(0.0625 / 56)).epsilon(1e-12));
    CHECK(c.all.pixels == 16);
    CHECK(c.all.max_abs == 0.5);
    CHECK(c.all.over_fail == c.edge.over_fail + c.interior.over_fail);
}

TEST_CASE("size mismatches are BadInput naming both sizes") {
    try {
        aa::compare_images(black(4, 4), black(4, 3));
        FAIL("no exception");
    } catch (const BadInput& e) {
        const std::string what = e.what();
        CHECK(what.find("4x4") != std::string::npos);
        CHECK(what.find("4x3") != std::string::npos);
    }
    CHECK_THROWS_AS(aa::count_over(black(2, 2), black(3, 2), 0), BadInput);
    CHECK_THROWS_AS(aa::diff_heatmap(black(2, 2), black(2, 1), 1), BadInput);
    const std::vector<std::uint8_t> short_mask(15, 0);
    CHECK_THROWS_AS(aa::compare_images(black(4, 4), black(4, 4), &short_mask), BadInput);
}

TEST_CASE("fraction_within and count_over count pixels by their largest channel error") {
    const Image ref = black(10, 10);
    Image test = ref;
    for (int x = 0; x < 3; ++x)
        test.set(x, 0, {2 / 255.0f, 0, 0, 1}); // two 8-bit steps
    test.set(5, 5, {0, 0, 3 / 255.0f, 1});     // three steps
    // k steps in float are a hair above k/255 in double, so "within k steps" is written with
    // half a step of slack, as suite tests should write it.
    CHECK(aa::count_over(test, ref, 2.5 / 255) == 1);
    CHECK(aa::count_over(test, ref, 1.5 / 255) == 4);
    CHECK(aa::count_over(test, ref, 0) == 4);
    CHECK(aa::fraction_within(test, ref, 2.5 / 255) == Approx(0.99));
    CHECK(aa::fraction_within(test, ref, 3.5 / 255) == 1.0);
    CHECK(aa::pixel_errors(test, ref)[5 * 10 + 5] == Approx(3 / 255.0));
}

TEST_CASE("NaN and infinity never hide below a threshold") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const Image ref = black(3, 1);
    Image test = ref;
    test.set(1, 0, {nan, 0, 0, 1});
    CHECK(aa::count_over(test, ref, 1e9) == 1);
    aa::Comparison c = aa::compare_images(test, ref);
    CHECK(c.all.nonfinite == 1);
    CHECK(c.all.over_fail == 1);
    CHECK((c.all.max_x == 1 && c.all.max_channel == 0));
    CHECK(aa::to_json(c.all)["rmse"].is_null()); // inf cannot be JSON: written as null
    // The same special on both sides is a match.
    Image both = ref;
    both.set(0, 0, {nan, inf, -inf, 1});
    CHECK(aa::count_over(both, both, 0) == 0);
    Image other = both;
    other.set(0, 0, {nan, 1, -inf, 1});
    CHECK(aa::count_over(other, both, 0) == 1);
}

TEST_CASE("to_json uses stable key names") {
    Image test = black(4, 4);
    test.set(2, 1, {0, 0.5f, 0, 1});
    const std::vector<std::uint8_t> mask(16, 1);
    const nlohmann::json j = aa::to_json(aa::compare_images(test, black(4, 4), &mask));
    for (const char* cls : {"all", "edge", "interior"}) {
        INFO(cls);
        for (const char* key : {"rmse", "psnr", "max_abs", "mean_abs", "max_at", "pixels",
                                "max_channel", "differing", "nonfinite"})
            CHECK(j[cls].contains(key));
        // Counts against thresholds nobody chose would read as failures (a zero threshold).
        CHECK_FALSE(j[cls].contains("over_fail"));
        CHECK_FALSE(j[cls].contains("over_warn"));
    }
    CHECK(j["all"]["max_at"] == nlohmann::json::array({2, 1}));
    CHECK(j["all"]["pixels"] == 16);
    CHECK(j["all"]["differing"] == 1);
    CHECK(j["interior"]["pixels"] == 0);
    CHECK(j["has_mask"] == true);
    CHECK(aa::to_json(aa::compare_images(test, test))["all"]["psnr"] == aa::kPsnrIdentical);
}

// ---------------------------------------------------------------------------------------------
// Pictures of the error.

TEST_CASE("diff heatmap: black where equal, visible for one step, white at full scale") {
    const Image ref = black(4, 1);
    Image test = ref;
    test.set(1, 0, {1 / 255.0f, 0, 0, 1});
    test.set(2, 0, {0.5f, 0, 0, 1});
    test.set(3, 0, {1, 0, 0, 1});
    const Image h = aa::diff_heatmap(test, ref, 1.0);
    CHECK(h.at(0, 0) == glm::vec4(0, 0, 0, 1));
    CHECK(h.at(3, 0) == glm::vec4(1, 1, 1, 1));
    const glm::vec4 small = h.at(1, 0);
    CHECK(small.b > 0.3f); // dark blue, not black, at 1/255 of full scale
    CHECK(small.b > small.r);
    auto brightness = [](glm::vec4 c) { return c.r + c.g + c.b; };
    CHECK(brightness(small) < brightness(h.at(2, 0)));
    CHECK(brightness(h.at(2, 0)) < brightness(h.at(3, 0)));
    CHECK_THROWS_AS(aa::diff_heatmap(test, ref, 0), BadInput);
}

TEST_CASE("error mask: magenta where the test lacks coverage, red where it has extra") {
    Image ref = black(4, 1), test = black(4, 1);
    ref.set(1, 0, {1, 1, 1, 1});     // reference covered, test not -> missing
    test.set(2, 0, {1, 1, 1, 1});    // test covered, reference not -> unexpected
    test.set(3, 0, {0, 0, 0, 0.5f}); // only alpha differs
    const Image m = aa::error_mask(test, ref, 0.5 / 255);
    CHECK(m.at(1, 0) == glm::vec4(1, 0, 1, 1));
    CHECK(m.at(2, 0) == glm::vec4(1, 0, 0, 1));
    CHECK(m.at(3, 0) == glm::vec4(1, 1, 0, 1));
    CHECK(m.at(0, 0).r <= 0.25f); // a passing pixel is dimmed context
}

// ---------------------------------------------------------------------------------------------
// Files.

TEST_CASE("PNG round trip is exact for 8-bit values, alpha included") {
    TempDir dir;
    Image img(16, 16);
    for (std::size_t i = 0; i < img.rgba.size(); ++i)
        img.rgba[i] = float((i * 7 + i / 4) % 256) / 255.0f;     // every value 0..255 appears
    img.set(3, 4, {200 / 255.0f, 100 / 255.0f, 50 / 255.0f, 0}); // colour under alpha 0
    img.set(5, 6, {26 / 255.0f, 3 / 255.0f, 250 / 255.0f, 1 / 255.0f});
    aa::write_image(dir / "a.png", img);
    const Image back = aa::read_image(dir / "a.png");
    REQUIRE((back.width == 16 && back.height == 16));
    CHECK(same_bits(back.rgba, img.rgba));
    // OIIO would premultiply on read and un-premultiply on write by default, which loses the
    // colour under alpha 0; the suite keeps stored values untouched.
    CHECK(back.at(3, 4) == img.at(3, 4));
    CHECK(back.at(5, 6) == img.at(5, 6));
    // Values between steps arrive as write_image documents: quantize8.
    const Image odd(2, 2, {0.3f, -1.0f, 7.0f, 0.5f});
    aa::write_image(dir / "odd.png", odd);
    CHECK(same_bits(aa::read_image(dir / "odd.png").rgba, aa::quantized8(odd).rgba));
}

TEST_CASE("EXR round trip is exact for floats") {
    TempDir dir;
    Image img = noise(7, 3);
    const float specials[] = {0.1f,
                              1e-30f,
                              -2.5f,
                              1e30f,
                              1e-40f /* denormal */,
                              std::numeric_limits<float>::infinity(),
                              1.0f / 3.0f};
    for (std::size_t i = 0; i < std::size(specials); ++i)
        img.rgba[i * 5] = specials[i];
    aa::write_image(dir / "a.exr", img);
    CHECK(same_bits(aa::read_image(dir / "a.exr").rgba, img.rgba));
}

TEST_CASE("rows are stored top row first on disk; memory row 0 is the bottom") {
    TempDir dir;
    Image img(3, 4, {0, 0, 1, 1}); // blue
    for (int x = 0; x < 3; ++x)
        img.set(x, 0, {1, 0, 0, 1}); // bottom row red
    for (const char* name : {"rows.png", "rows.exr"}) {
        INFO(name);
        aa::write_image(dir / name, img);
        int w, h, nc;
        const std::vector<float> raw = raw_top_down(dir / name, w, h, nc);
        REQUIRE((w == 3 && h == 4 && nc == 4));
        const float* first = &raw[0];
        const float* last = &raw[std::size_t(h - 1) * w * nc];
        CHECK((first[0] == 0 && first[2] == 1)); // the file's first row is the top: blue
        CHECK((last[0] == 1 && last[2] == 0));   // the file's last row is the bottom: red
        CHECK(aa::read_image(dir / name).at(1, 0) == glm::vec4(1, 0, 0, 1));
    }
    // Masks follow the same convention.
    std::vector<std::uint8_t> mask(12, 0);
    mask[0] = 1; // (0, 0), bottom left
    aa::write_mask(dir / "mask.png", mask, 3, 4);
    int w, h, nc;
    const std::vector<float> raw = raw_top_down(dir / "mask.png", w, h, nc);
    REQUIRE((w == 3 && h == 4 && nc == 1)); // grayscale
    CHECK(raw[std::size_t(h - 1) * w] == 1.0f);
    CHECK(raw[0] == 0.0f);
}

TEST_CASE("truncated and garbage files are BadInput") {
    TempDir dir;
    aa::write_image(dir / "full.png", noise(64, 64));
    aa::write_image(dir / "full.exr", noise(64, 64));
    for (const char* ext : {".png", ".exr"}) {
        const std::string bytes = file_bytes(dir / ("full" + std::string(ext)));
        for (std::size_t keep : {bytes.size() / 2, std::size_t(40), std::size_t(0)}) {
            INFO(ext << " cut to " << keep << " of " << bytes.size() << " bytes");
            const fs::path cut = dir / ("cut" + std::to_string(keep) + ext);
            write_bytes(cut, bytes.substr(0, keep));
            CHECK_THROWS_AS(aa::read_image(cut), BadInput);
        }
    }
    write_bytes(dir / "text.png", "this is not a png\n");
    CHECK_THROWS_AS(aa::read_image(dir / "text.png"), BadInput);
    CHECK_THROWS_AS(aa::read_image(dir / "missing.png"), BadInput);
}

TEST_CASE("unknown extensions and missing folders are BadInput and leave no file") {
    TempDir dir;
    CHECK_THROWS_AS(aa::write_image(dir / "a.bmp", black(2, 2)), BadInput);
    CHECK_THROWS_AS(aa::write_image(dir / "noext", black(2, 2)), BadInput);
    CHECK_THROWS_AS(aa::format_for_path("x.tiff"), BadInput);
    CHECK(aa::format_for_path("X.PNG") == aa::ImageFormat::Png);
    const fs::path missing = dir / "missing" / "a.png";
    CHECK_THROWS_AS(aa::write_image(missing, black(2, 2)), BadInput);
    CHECK_THROWS_AS(aa::write_mask(missing, std::vector<std::uint8_t>(4), 2, 2), BadInput);
    CHECK(!fs::exists(missing.parent_path()));
    CHECK(fs::is_empty(dir.path)); // no temporaries either
}

// A file-size limit (RLIMIT_FSIZE) for one scope: every write past `bytes` of a file fails with
// EFBIG, as ENOSPC does on a full disk, with SIGXFSZ ignored as the programs do (tool_main.h).
struct FileSizeLimit {
    rlimit old{};
    void (*old_handler)(int);
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &old);
        old_handler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit now = old;
        now.rlim_cur = bytes; // the soft limit only: it can be raised back to the hard one
        REQUIRE(setrlimit(RLIMIT_FSIZE, &now) == 0);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &old);
        std::signal(SIGXFSZ, old_handler);
    }
};

// The message of what `f` throws as WriteFailed ("" if it throws nothing; other kinds fail).
template <class F> std::string write_failure(F&& f) {
    try {
        f();
    } catch (const aa::WriteFailed& e) {
        return e.what();
    }
    return "";
}

TEST_CASE("a write that fails midway (a full disk) is WriteFailed naming the file; no file stays") {
    TempDir dir;
    const Image img = noise(64, 64); // 16 KiB of noise: compresses to far more than the limit
    for (const char* name : {"big.png", "big.exr"}) {
        const fs::path path = dir / name;
        std::string msg;
        {
            FileSizeLimit limit(1024);
            msg = write_failure([&] { aa::write_image(path, img); });
        }
        CHECK(msg == "cannot write '" + path.string() + "': " + std::strerror(EFBIG));
        CHECK(fs::is_empty(dir.path)); // neither the file nor a temporary
    }
    {
        FileSizeLimit limit(16);
        CHECK(!write_failure([&] { aa::write_text_atomically(dir / "t.txt", "0123456789abcdefg"); })
                   .empty());
        CHECK(!write_failure([&] { aa::write_mask(dir / "m.png", {1, 0, 0, 1}, 2, 2); }).empty());
    }
    CHECK(fs::is_empty(dir.path));
    // Without the limit the same writes succeed: the failures were the limit's.
    aa::write_image(dir / "big.png", img);
    CHECK(fs::file_size(dir / "big.png") > 1024);
}

TEST_CASE("OutputFiles: one output failing removes the complete temporaries of the others") {
    TempDir dir;
    std::string msg;
    {
        aa::OutputFiles files;
        files.add("--small", dir / "small.txt");
        files.add("--big", dir / "big.txt");
        {
            FileSizeLimit limit(100);
            files.stage(dir / "small.txt", std::string(50, 's'));
            msg = write_failure([&] { files.stage(dir / "big.txt", std::string(5000, 'b')); });
        }
        // small.txt's temporary, complete, waiting for a commit() that will not come.
        CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);
    }
    CHECK(msg == "cannot write '" + (dir / "big.txt").string() + "': " + std::strerror(EFBIG));
    CHECK(fs::is_empty(dir.path));
    {
        aa::OutputFiles files;
        files.add("--small", dir / "small.txt");
        files.stage(dir / "small.txt", "complete");
        files.commit();
    }
    CHECK(file_bytes(dir / "small.txt") == "complete");
}

TEST_CASE("utf8_replaced keeps UTF-8 and replaces what is not UTF-8 by U+FFFD") {
    const std::string fffd = "\xef\xbf\xbd";
    CHECK(aa::utf8_replaced("plain") == "plain");
    const std::string valid = "sc\xc3\xa8ne \xe2\x82\xac \xf0\x9f\x98\x80 \xf4\x8f\xbf\xbf";
    CHECK(aa::utf8_replaced(valid) == valid);
    CHECK(aa::utf8_replaced("sc\xe8ne") == "sc" + fffd + "ne");           // Latin-1 e-grave
    CHECK(aa::utf8_replaced("\xc0\xaf") == fffd + fffd);                  // overlong '/'
    CHECK(aa::utf8_replaced("\xed\xa0\x80") == fffd + fffd + fffd);       // a surrogate
    CHECK(aa::utf8_replaced("\xf4\x90\x80\x80") == fffd + fffd + fffd + fffd); // > U+10FFFF
    CHECK(aa::utf8_replaced("x\xe2\x82") == "x" + fffd); // cut short: one maximal subpart
    CHECK(aa::utf8_replaced(std::string("a\0b", 3)) == std::string("a\0b", 3));
    // A document with such bytes in a key and a value: dump() throws, the replaced one does not.
    const nlohmann::json j = {{"sc\xe8ne", {"\xffout.png", 1.5}}};
    CHECK_THROWS(j.dump());
    const nlohmann::json k = aa::utf8_json(j);
    CHECK(k.dump() == "{\"sc" + fffd + "ne\":[\"" + fffd + "out.png\",1.5]}");
    CHECK(aa::json_text(j) == k.dump()); // nlohmann's replacement agrees for single bytes
}


TEST_CASE("writing the same image twice gives identical bytes") {
    TempDir dir;
    const Image img = noise(32, 16);
    aa::write_image(dir / "a.png", img);
    aa::write_image(dir / "a.exr", img);
    // A timestamp has one-second resolution: cross a second boundary so one would show.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    aa::write_image(dir / "b.png", img);
    aa::write_image(dir / "b.exr", img);
    CHECK(file_bytes(dir / "a.png") == file_bytes(dir / "b.png"));
    CHECK(file_bytes(dir / "a.exr") == file_bytes(dir / "b.exr"));
    auto in = OIIO::ImageInput::open((dir / "a.exr").string());
    REQUIRE(in);
    CHECK(in->spec().get_string_attribute("DateTime").empty());
}

TEST_CASE("edge mask files: exact round trip, 0.5 threshold, size checked") {
    TempDir dir;
    std::vector<std::uint8_t> mask(5 * 3);
    for (std::size_t i = 0; i < mask.size(); ++i)
        mask[i] = (i * 7 % 3) == 0;
    aa::write_mask(dir / "m.png", mask, 5, 3);
    CHECK(aa::read_mask(dir / "m.png", 5, 3) == mask);
    CHECK_THROWS_AS(aa::read_mask(dir / "m.png", 3, 5), BadInput);
    CHECK_THROWS_AS(aa::write_mask(dir / "m.exr", mask, 5, 3), BadInput);
    CHECK_THROWS_AS(aa::write_mask(dir / "n.png", mask, 4, 3), BadInput);
    // Any image is read as a mask by the mean of R, G, B against 0.5 (EXR keeps 0.49 exact).
    Image gray(2, 1);
    gray.set(0, 0, {0.49f, 0.49f, 0.49f, 1});
    gray.set(1, 0, {0.51f, 0.51f, 0.51f, 0});
    aa::write_image(dir / "g.exr", gray);
    CHECK(aa::read_mask(dir / "g.exr", 2, 1) == std::vector<std::uint8_t>{0, 1});
}

// ---------------------------------------------------------------------------------------------
// The imgcompare program: one worker process for the whole test binary (worker_client.h).

namespace {

std::string imgcompare_path() {
    if (const char* bin = std::getenv("AA_BIN_DIR")) return std::string(bin) + "/imgcompare";
#ifdef AA_IMGCOMPARE_PATH
    return AA_IMGCOMPARE_PATH;
#else
    return "imgcompare";
#endif
}

// Runs imgcompare with `args`, stdout to `out`, stderr to `err`; returns the exit status.
int imgcompare(const TempDir& dir, const std::string& args, std::string* out = nullptr,
               std::string* err = nullptr) {
    static aa::test::BatchedProgram program(imgcompare_path());
    const aa::test::ProgramRun r = program.run(dir.path.string(), args);
    if (out) *out = r.out;
    if (err) *err = r.err;
    REQUIRE(r.status >= 0);
    REQUIRE(r.status < 128); // not killed by a signal
    return r.status;
}

} // namespace

TEST_CASE("imgcompare: exit 0 pass, 1 fail, 2 bad input") {
    TempDir dir;
    INFO("binary: " << imgcompare_path());
    REQUIRE(fs::exists(imgcompare_path()));
    const Image ref = black(4, 4);
    Image off = ref;
    off.set(2, 1, {0, 0.5f, 0, 1}); // 1 of 16 pixels = 6.25 % off by 0.5
    aa::write_image(dir / "ref.png", ref);
    aa::write_image(dir / "same.png", ref);
    aa::write_image(dir / "off.png", off);
    aa::write_image(dir / "small.png", black(4, 3));
    const std::string png = file_bytes(dir / "off.png");
    write_bytes(dir / "cut.png", png.substr(0, png.size() / 2));
    std::vector<std::uint8_t> mask(16, 0);
    mask[1 * 4 + 2] = 1;
    aa::write_mask(dir / "mask.png", mask, 4, 4);
    aa::write_mask(dir / "mask3.png", std::vector<std::uint8_t>(12), 4, 3);

    SECTION("pass and fail by threshold and percentage") {
        CHECK(imgcompare(dir, "same.png ref.png") == 0);
        CHECK(imgcompare(dir, "off.png ref.png") == 1);
        CHECK(imgcompare(dir, "off.png ref.png --fail 0.6") == 0);
        CHECK(imgcompare(dir, "off.png ref.png --fail 2/255") == 1);
        CHECK(imgcompare(dir, "off.png ref.png --failpercent 7") == 0);
        CHECK(imgcompare(dir, "off.png ref.png --failpercent 6") == 1);
        CHECK(imgcompare(dir, "off.png ref.png --failpercent 7 --hardfail 0.4") == 1);
        CHECK(imgcompare(dir, "off.png ref.png --fail 0.6 --warn 0.1") == 0); // warning only
    }
    SECTION("human output names the worst pixel in GL and file coordinates") {
        std::string out;
        CHECK(imgcompare(dir, "off.png ref.png --edge-mask mask.png", &out) == 1);
        INFO(out);
        CHECK(out.find("at (2, 1) G [y up; file row 2]") != std::string::npos);
        CHECK(out.find("edge") != std::string::npos);
        CHECK(out.find("interior") != std::string::npos);
        CHECK(out.find("FAIL") != std::string::npos);
    }
    SECTION("--json prints one line with the metrics and the result") {
        std::string out;
        CHECK(imgcompare(dir, "off.png ref.png --edge-mask mask.png --json", &out) == 1);
        REQUIRE(std::count(out.begin(), out.end(), '\n') == 1);
        const nlohmann::json j = nlohmann::json::parse(out);
        CHECK(j["result"] == "fail");
        CHECK(j["edge"]["pixels"] == 1);
        CHECK(j["edge"]["max_abs"] == Approx(128 / 255.0)); // 0.5 stored in 8 bits
        CHECK(j["interior"]["max_abs"] == 0);
        CHECK(j["all"]["max_at"] == nlohmann::json::array({2, 1}));
        CHECK(imgcompare(dir, "same.png ref.png --json", &out) == 0);
        CHECK(nlohmann::json::parse(out)["result"] == "pass");
    }
    SECTION("--diff writes a heatmap, also when the comparison fails") {
        CHECK(imgcompare(dir, "off.png ref.png --diff d.png --error-mask e.png") == 1);
        const Image d = aa::read_image(dir / "d.png");
        CHECK(d.at(2, 1) == glm::vec4(1, 1, 1, 1)); // the only error is the full scale
        CHECK(d.at(0, 0) == glm::vec4(0, 0, 0, 1));
        CHECK(aa::read_image(dir / "e.png").at(2, 1) == glm::vec4(1, 0, 0, 1)); // lighter
    }
    SECTION("bad input: exit 2, one line on stderr, no diff left behind") {
        const char* bad[] = {"off.png small.png --diff d.png", // size mismatch
                             "off.png missing.png --diff d.png",
                             "off.png cut.png --diff d.png", // truncated
                             "off.png ref.png --diff nofolder/d.png",
                             "off.png ref.png --diff d.bmp",
                             "off.png ref.png --fail -1 --diff d.png",
                             "off.png ref.png --fail abc --diff d.png",
                             "off.png ref.png --failpercent 101 --diff d.png",
                             "off.png ref.png --edge-mask mask3.png --diff d.png",
                             "off.png ref.png --bogus",
                             "off.png"};
        for (const char* args : bad) {
            std::string err;
            INFO(args);
            CHECK(imgcompare(dir, args, nullptr, &err) == 2);
            INFO(err);
            CHECK(std::count(err.begin(), err.end(), '\n') == 1);
            CHECK(!fs::exists(dir / "d.png"));
            CHECK(!fs::exists(dir / "d.bmp"));
            for (const auto& entry : fs::directory_iterator(dir.path)) // no temporaries
                CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
        }
        std::string err;
        imgcompare(dir, "off.png small.png", nullptr, &err);
        CHECK(err.find("4x4") != std::string::npos);
        CHECK(err.find("4x3") != std::string::npos);
    }
}
