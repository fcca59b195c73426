// TOML scene files -> validated Scene. Every error names the file, the key and the limit.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "input_error.hpp"
#include "scene.hpp"

namespace hopper {

struct SceneError : InputError {
  using InputError::InputError;
};

// Overrides are "section.key=value" strings (the CLI's --set), applied after the file.
Scene read_scene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene(const std::string& toml_text, const std::string& name,
                  const std::vector<std::string>& overrides = {});

// Geometry and consistency checks that span several keys (called by the reader).
void validate_scene(const Scene& s);

// The resolved scene as TOML (every parameter, explicit walls and grains): what the
// results file stores and what the scene hash is computed over.
std::string canonical_toml(const Scene& s);

}  // namespace hopper
