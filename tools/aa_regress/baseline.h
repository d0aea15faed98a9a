// Baselines: PNG (or, for the driver-independent reference, EXR) files of accepted outputs,
// `<test>_1.png`, `<test>_2.png`, ... each carrying its provenance (what rendered it) inside
// the file, so that image and provenance are replaced together by one rename and a SIGKILL at
// any moment leaves either the old file or the new one, never a mix.
//
// PNG: a tEXt chunk with keyword "aa-regress" holding one line of JSON, placed just before
// IEND (PNG 1.2, section 4.2.3: text chunks may appear anywhere between IHDR and IEND; readers
// ignore unknown text). EXR baselines keep their provenance in a `.json` beside them: they hold
// only the exact reference, which is independent of the renderer, so the pair is written
// EXR first and a stale JSON can only under-describe, never misdescribe, the pixels.
#pragma once

#include "image/image.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace aa::regress {

inline constexpr const char* kProvenanceKeyword = "aa-regress";

// The provenance stored in a baseline PNG, or nullopt when it has none. Throws BadInput naming
// the file when it is not a complete PNG (bad signature, truncated chunk, bad CRC) or its
// provenance is not JSON.
std::optional<nlohmann::json> read_png_provenance(const std::filesystem::path& png);

// Writes `image` as an 8-bit PNG with `provenance` to `path`, atomically (temporary beside the
// target, then rename). `scratch` is a folder of this run for the intermediate file.
void write_png_baseline(const std::filesystem::path& path, const Image& image,
                        const nlohmann::json& provenance, const std::filesystem::path& scratch);

// The PNG bytes of `png_bytes` with a tEXt chunk (keyword, text) inserted before IEND.
std::string with_text_chunk(const std::string& png_bytes, const std::string& keyword,
                            const std::string& text, const std::string& origin);

} // namespace aa::regress
