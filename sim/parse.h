#pragma once
/// @file
/// Number parsing for every value read from a file or the command line:
/// the whole string (after trimming ASCII white space) must be consumed, the
/// value must be finite. No locale, no "2.5kg" -> 2.5, no "nan", no "0x10".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mrsim::sim {

/// Parses one finite decimal number; std::nullopt when `text` is anything else.
std::optional<double> ParseFinite(std::string_view text);

/// Parses a base-10 integer (optional leading '-'); std::nullopt otherwise.
std::optional<std::int64_t> ParseInteger(std::string_view text);

/// Splits on ASCII white space and parses every token with ParseFinite;
/// std::nullopt if any token is not a finite number.
std::optional<std::vector<double>> ParseFiniteList(std::string_view text);

/// Removes leading and trailing ASCII white space.
std::string_view Trim(std::string_view text);

/// At most `max_chars` characters of `text` for an error message: control
/// and non-ASCII bytes become '?', and a cut text ends in "... (N bytes)".
/// Input files are untrusted: a 100 MB value must not become a 100 MB line.
std::string Excerpt(std::string_view text, std::size_t max_chars = 60);

}  // namespace mrsim::sim
