#include "experiments/json_input.h"

#include <algorithm>
#include <cstdio>

#include "sim/error.h"
#include "sim/input_file.h"
#include "sim/parse.h"

namespace mrsim::experiments {

namespace {

// Thrown by the parser callback; caught in ParseJsonText.
struct TooDeep {};

long LineAt(const std::string& text, size_t at) {
  at = std::min(at, text.size());
  return 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
}

// Byte offset where the nesting first exceeds `max_depth` (strings skipped).
size_t DepthExceededAt(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false, escape = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escape) escape = false;
      else if (c == '\\') escape = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return text.size();
}

}  // namespace

std::string ReadTextFile(const std::string& path) {
  try {
    return sim::ReadInputFile(path, kMaxJsonBytes, "file");
  } catch (const sim::FileError& e) {
    throw InputError(e.diagnostics().empty() ? std::string(e.what()) : e.diagnostics()[0].ToString());
  }
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  using nlohmann::json;
  if (text.size() > kMaxJsonBytes)
    throw InputError(source + ": JSON text larger than " + sim::SizeText(kMaxJsonBytes));
  // The parser is iterative, but every later walk (dump(), destructors of
  // deep values in some versions, our readers) must not meet unbounded depth.
  const json::parser_callback_t limit_depth = [](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth)
      throw TooDeep{};
    return true;
  };
  try {
    return json::parse(text, limit_depth);
  } catch (const TooDeep&) {
    const size_t at = DepthExceededAt(text, kMaxJsonDepth);
    throw InputError(source + ":" + std::to_string(LineAt(text, at)) + ": arrays and objects nested deeper than " +
                     std::to_string(kMaxJsonDepth) + " levels");
  } catch (const json::parse_error& e) {
    // Report the line of the byte offset nlohmann gives; its message quotes
    // the last token read, which may be huge: cut it.
    const size_t at = std::min<size_t>(e.byte, text.size());
    throw InputError(source + ":" + std::to_string(LineAt(text, at)) + ": invalid JSON: " + sim::Excerpt(e.what(), 300));
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    throw InputError(source + ": invalid JSON: " + sim::Excerpt(e.what(), 300));
  }
}

std::string Describe(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::array:
      return "an array of " + std::to_string(j.size()) + " elements";
    case nlohmann::json::value_t::object:
      return "an object of " + std::to_string(j.size()) + " fields";
    case nlohmann::json::value_t::string: {
      std::string out(1, '"');  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "\"" + s.
      out += sim::Excerpt(j.get_ref<const std::string&>(), 40);
      out += '"';
      return out;
    }
    case nlohmann::json::value_t::binary:
      return "binary data";
    default:
      return j.dump();  // A scalar: short and not recursive.
  }
}

void Reader::Fail(const std::string& field, const std::string& msg) const {
  throw InputError(source_ + ": " + sim::Excerpt(field, 120) + ": " + (msg.size() > 400 ? sim::Excerpt(msg, 400) : msg));
}

std::string Reader::Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace mrsim::experiments
