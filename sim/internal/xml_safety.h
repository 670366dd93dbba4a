#pragma once
/// @file
/// Parsing untrusted XML (world files, URDFs) with tinyxml2 under limits:
/// no DOCTYPE or ENTITY declarations (tinyxml2 keeps them as "unknown"
/// nodes and expands nothing, but a file declaring an external entity is not
/// one mrsim writes and is refused rather than silently half-read), a bounded
/// element depth and element count. Private to sim/.

#include <tinyxml2.h>

#include <string>

namespace mrsim::sim::internal {

/// Limits on the XML tree; the defaults hold for every world and URDF file
/// (the deepest element of a world file, a mesh <uri>, is at depth 8).
struct XmlLimits {
  int max_depth = 32;               ///< Element nesting, the root being depth 1.
  long long max_elements = 2'000'000;  ///< Elements in the whole document.
};

/// Parses `text` into `doc` and checks it against `limits`; `kind` ("world
/// file", "URDF") names the input in messages. Throws FileError
/// (`FILE:LINE: message`) on malformed XML, a DOCTYPE / ENTITY / other `<!`
/// declaration, nesting deeper than max_depth or more than max_elements
/// elements.
void ParseXmlSafely(tinyxml2::XMLDocument* doc, const std::string& text, const std::string& file,
                    const XmlLimits& limits = {});

}  // namespace mrsim::sim::internal
