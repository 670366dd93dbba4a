#include "sim/internal/xml_safety.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "sim/error.h"
#include "sim/parse.h"

namespace mrsim::sim::internal {

namespace {

int LineOf(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(std::min(pos, text.size())), '\n'));
}

// The first DOCTYPE or ENTITY declaration outside comments, or npos.
std::size_t FindDeclaration(const std::string& text) {
  std::size_t i = 0;
  while ((i = text.find("<!", i)) != std::string::npos) {
    if (text.compare(i, 4, "<!--") == 0) {
      const std::size_t end = text.find("-->", i + 4);
      if (end == std::string::npos) return std::string::npos;
      i = end + 3;
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t end = text.find("]]>", i + 9);
      if (end == std::string::npos) return std::string::npos;
      i = end + 3;
    } else {
      return i;
    }
  }
  return std::string::npos;
}

}  // namespace

void ParseXmlSafely(tinyxml2::XMLDocument* doc, const std::string& text, const std::string& file,
                    const XmlLimits& limits) {
  // DOCTYPE (and with it ENTITY declarations, external or not) first: a
  // declaration with an internal subset is not even well-formed for tinyxml2.
  if (const std::size_t at = FindDeclaration(text); at != std::string::npos) {
    throw FileError({{file, LineOf(text, at), "",
                      "XML declarations such as <!DOCTYPE> and <!ENTITY> are not allowed (no DTDs, no external "
                      "entities), got \"" + Excerpt(std::string_view(text).substr(at), 40) + "\""}});
  }
  if (doc->Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    const char* why = doc->ErrorStr();
    throw FileError({{file, std::max(1, doc->ErrorLineNum()), "",
                      "XML error: " + Excerpt(why ? why : "malformed XML", 300)}});
  }
  // Iterative walk: depth, element count, and any node tinyxml2 kept as
  // "unknown" (a `<!...>` construct the scan above did not see).
  std::vector<std::pair<const tinyxml2::XMLNode*, int>> stack;
  for (const tinyxml2::XMLNode* n = doc->FirstChild(); n; n = n->NextSibling()) stack.emplace_back(n, 1);
  long long elements = 0;
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (node->ToUnknown()) {
      throw FileError({{file, std::max(1, node->GetLineNum()), "",
                        "XML declarations such as <!DOCTYPE> and <!ENTITY> are not allowed, got \"<!" +
                            Excerpt(node->Value() ? node->Value() : "", 40) + "\""}});
    }
    const tinyxml2::XMLElement* e = node->ToElement();
    if (!e) continue;
    if (depth > limits.max_depth) {
      throw FileError({{file, std::max(1, e->GetLineNum()), "<" + Excerpt(e->Name(), 40) + ">",
                        "elements nested deeper than " + std::to_string(limits.max_depth) + " levels"}});
    }
    if (++elements > limits.max_elements) {
      throw FileError({{file, std::max(1, e->GetLineNum()), "",
                        "more than " + std::to_string(limits.max_elements) + " XML elements"}});
    }
    for (const tinyxml2::XMLNode* c = e->FirstChild(); c; c = c->NextSibling()) stack.emplace_back(c, depth + 1);
  }
}

}  // namespace mrsim::sim::internal
