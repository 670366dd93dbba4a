#include "sim/parse.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "sim/error.h"

namespace mrsim::sim {

std::string Excerpt(std::string_view text, std::size_t max_chars) {
  std::string s;
  const std::size_t n = std::min(text.size(), max_chars);
  s.reserve(n + 24);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    s.push_back(c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?');
  }
  if (text.size() > max_chars) s += "... (" + std::to_string(text.size()) + " bytes)";
  return s;
}

std::string Diagnostic::ToString() const {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s += ':';
    s.append(std::to_string(line));
  }
  s += ": ";
  // Element and message are cut: whatever built them, one problem stays one
  // readable line.
  if (!element.empty()) s += Excerpt(element, 200) + ": ";
  s += message.size() > 1000 ? Excerpt(message, 1000) : message;
  return s;
}

namespace {
std::string Join(const std::vector<Diagnostic>& d) {
  std::string s;
  constexpr size_t kMaxLines = 100;  // A file with a million bad elements is still a short message.
  for (size_t i = 0; i < d.size() && i < kMaxLines; ++i) {
    if (i) s += "\n";
    s += d[i].ToString();
  }
  if (d.size() > kMaxLines) s += "\n... and " + std::to_string(d.size() - kMaxLines) + " more problems";
  return s.empty() ? std::string("invalid input") : s;
}
bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

FileError::FileError(std::vector<Diagnostic> diagnostics)
    : SimError(Join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::string_view Trim(std::string_view t) {
  while (!t.empty() && IsSpace(t.front())) t.remove_prefix(1);
  while (!t.empty() && IsSpace(t.back())) t.remove_suffix(1);
  return t;
}

std::optional<double> ParseFinite(std::string_view text) {
  text = Trim(text);
  if (text.empty()) return std::nullopt;
  // from_chars rejects a leading '+', which SDF files do write: accept one.
  if (text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  }
  // Only decimal notation: digits, sign, point, exponent. This rules out
  // "inf", "nan" and hexadecimal before from_chars sees them.
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || c == '-' || c == '.' || c == 'e' || c == 'E' || c == '+')) return std::nullopt;
  }
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> ParseInteger(std::string_view text) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, 10);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<std::vector<double>> ParseFiniteList(std::string_view text) {
  std::vector<double> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && IsSpace(text[i])) ++i;
    if (i >= text.size()) break;
    size_t j = i;
    while (j < text.size() && !IsSpace(text[j])) ++j;
    const auto v = ParseFinite(text.substr(i, j - i));
    if (!v) return std::nullopt;
    out.push_back(*v);
    i = j;
  }
  return out;
}

}  // namespace mrsim::sim
