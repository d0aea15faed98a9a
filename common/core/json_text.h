// JSON made text, for every JSON the suite prints or writes (common/, tools/).
//
// nlohmann's dump() throws type_error 316 on a string that is not UTF-8, and such strings do
// reach the suite's JSON: a scene's name is its file's stem, outputs are paths, and POSIX names
// are bytes (a Latin-1 "sc\xe8ne.json" is a file like any other). The rule: such bytes are
// replaced by U+FFFD, never refused and never thrown. Refusing them up front would need every
// source of a string listed (paths, stems, scene fields, driver strings) and would make --json
// change which files a program accepts; the JSON is a report, and the messages on stderr still
// show the raw bytes as \xNN (one_line, core/errors.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace aa {

// `text` with what is not well-formed UTF-8 replaced by U+FFFD, as nlohmann's serializer does
// it (error_handler_t::replace): the library's validator, not a second one.
inline std::string utf8_replaced(std::string_view text) {
    const nlohmann::json as_json = std::string(text);
    const std::string quoted =
        as_json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return nlohmann::json::parse(quoted).get<std::string>();
}

// `j` with every string in it, keys included, made UTF-8 by utf8_replaced: a document that any
// later dump() takes, for JSON handed to code that dumps it itself (SampleApp::result_json).
template <class Json> Json utf8_json(const Json& j) {
    return Json::parse(j.dump(-1, ' ', false, Json::error_handler_t::replace));
}

// j.dump(indent), with bytes that are not UTF-8 replaced by U+FFFD instead of throwing.
template <class Json> std::string json_text(const Json& j, int indent = -1) {
    return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

} // namespace aa
