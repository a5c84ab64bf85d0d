// Small text helpers shared by the loaders and writers.
//
// Promise: number formatting is locale-independent and fixed ("%.6f" style), so
// outputs are byte-identical across runs; parsing is strict (the whole field must be a
// number).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amm {

std::string format_fixed(double v, int decimals = 6);
// The shortest text that reads back as exactly `v` (integers without a decimal point).
std::string format_number(double v);
std::string_view trim(std::string_view s);
// ASCII letters upper-cased, every other byte as is (column titles: "CIRCULAR").
std::string upper_case(std::string s);
std::vector<std::string_view> split(std::string_view s, char sep);
// The pieces would be views into a temporary that dies at the end of the statement.
std::vector<std::string_view> split(std::string&& s, char sep) = delete;
std::optional<double> parse_double(std::string_view s);
std::optional<long long> parse_int(std::string_view s);
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `word` by edit distance, if close enough to be a likely typo.
std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates);
std::string json_escape(std::string_view s);
// `v` as 16 lowercase hexadecimal digits, no prefix ("00000000000000ff").
std::string hex(std::uint64_t v);
// `s` made safe for one line of an error message: control bytes and bytes that are not
// valid UTF-8 become \xNN, and the text is cut to about max_bytes (then "...").
std::string one_line(std::string_view s, std::size_t max_bytes = 1000);

}  // namespace amm
