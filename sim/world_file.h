#pragma once
/// @file
/// World files: an SDFormat 1.9 subset plus `mrsim:` elements, read into a
/// WorldDef (format: docs/worlds.md). Every number is parsed whole and
/// checked finite and in range; included URDFs and meshes are loaded and
/// validated; nothing is returned unless the whole file is valid. Errors are
/// `FILE:LINE: <element>: message`, one per problem.

#include <string>
#include <vector>

#include "sim/error.h"
#include "sim/world_def.h"

namespace mrsim::sim {

class Assets;

/// The XML namespace of mrsim's own elements (`xmlns:mrsim="..."`).
inline constexpr const char* kMrsimNamespace = "https://mrsim.dev/sdf/1";

/// Loads and validates the world file at `path`: every element, then the
/// mission as a whole (sim/world_validate.h). Relative URIs resolve against
/// the file's directory; mesh URIs must resolve inside its folder tree or the
/// models folder. Throws FileError listing every problem; warnings are in
/// WorldDef::warnings. Included URDFs and meshes are read into `assets` when
/// given (sim/assets.h), so that a Model compiled from the result reads no
/// file again.
WorldDef LoadWorldFile(const std::string& path, Assets* assets = nullptr);

/// As LoadWorldFile for text in memory; `file` names it in messages and its
/// directory resolves relative URIs.
WorldDef ParseWorld(const std::string& xml, const std::string& file, Assets* assets = nullptr);

/// Checks a world file or, when its root element is `<robot>`, a URDF.
/// Returns every problem (empty: valid) and appends a world's warnings
/// (WorldDef::warnings) to `warnings` when given. Does not throw on bad input.
std::vector<Diagnostic> CheckFile(const std::string& path, std::vector<Diagnostic>* warnings = nullptr);

/// The SDF text of `def`. File paths (URDFs, meshes) are written relative to
/// `output_dir` when they are absolute or relative to the working directory.
/// Numbers are written with 17 significant digits, so ParseWorld returns the
/// same values.
std::string WorldToSdf(const WorldDef& def, const std::string& output_dir);

/// Writes `content` to `path` atomically: a temporary file in the same
/// directory, flushed, then renamed over `path`. Throws SimError on failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

}  // namespace mrsim::sim
