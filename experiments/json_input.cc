#include "experiments/json_input.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace mrsim::experiments {

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  using nlohmann::json;
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Report the line of the byte offset nlohmann gives.
    const size_t at = std::min<size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    throw InputError(source + ":" + std::to_string(line) + ": invalid JSON: " + e.what());
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    throw InputError(source + ": invalid JSON: " + e.what());
  }
}

}  // namespace mrsim::experiments
