// One defaults table for every scalar scene parameter: key (with its unit), default,
// allowed range and meaning. The TOML reader, `hopper params` (docs/scene.md) and the
// tests all read this table, so a default or a limit is named once.
#pragma once
#include <span>
#include <string_view>

#include "scene.hpp"

namespace hopper {

enum class ParamKind { real, integer, boolean, choice };

struct ParamSpec {
  std::string_view section;  // TOML table
  std::string_view key;      // key within the table; the suffix names the unit
  ParamKind kind;
  double def;                // default, in the key's unit (bools: 0/1; choices: index)
  double lo, hi;             // allowed closed range, in the key's unit
  double to_si;              // factor from the key's unit to SI (mm -> m: 1e-3)
  std::string_view choices;  // for ParamKind::choice: "a|b"
  std::string_view doc;
  // Where the value lives in a Scene (SI). Exactly one is set, by kind.
  double* (*real)(Scene&) = nullptr;
  bool* (*boolean)(Scene&) = nullptr;
  std::int64_t* (*integer)(Scene&) = nullptr;
  void (*set_choice)(Scene&, int) = nullptr;
  int (*get_choice)(const Scene&) = nullptr;
  // Whether the settled pile depends on it: false for what may change between `hopper fill`
  // and the runs from its pile (the outlet, [run], [clog], [measure], [output]); those are
  // left out of the fill hash (run/state_files.hpp), so one pile serves them all.
  bool shapes_pile = true;
  // False for a key added after results were committed: the canonical TOML (the scene's
  // sha256, the goldens' scenes) leaves it out at its default, so older scenes stay identical.
  bool written_at_default = true;
};

std::span<const ParamSpec> scene_params();
const ParamSpec* find_param(std::string_view section, std::string_view key);
// Whether any parameter of `section` shapes the settled pile.
bool section_shapes_pile(std::string_view section);

// A choice parameter's names: the index of `name` in p.choices (-1: not one of them), and
// the name of index i. The reader parses a choice once into its enum (Scene); nothing
// downstream compares the names.
int choice_index(const ParamSpec& p, std::string_view name);
std::string_view choice_name(const ParamSpec& p, int i);

// Value of a parameter in a scene, in the key's unit (for printing and hashing).
double param_value(const ParamSpec& p, const Scene& s);
void set_param(const ParamSpec& p, Scene& s, double value_in_key_unit);

}  // namespace hopper
