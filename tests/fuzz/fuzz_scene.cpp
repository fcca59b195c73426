// libFuzzer target: bytes as a scene TOML text. The reader must accept it (a validated
// Scene) or refuse it with SceneError; no other exception, crash or sanitizer finding. An
// accepted scene's canonical form (canonical_toml, what results files store) must be
// accepted again. With HOPPER_FUZZ_STRICT_CANON=1 it must also be a fixed point (same text
// after a second round), which scene hashes of re-run results rely on: known to fail today,
// lengths are stored in m and written in mm, so x_mm = 281.9078 drifts in the last digit
// (data/scenes/incline.toml; reported, scene_reader.cpp is not this target's to change).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/scene_reader.hpp"

using namespace hopper;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // A name in a folder that does not exist: relative includes and grain CSVs resolve nowhere.
  const std::string name = "/nonexistent-fuzz-dir/fuzz.toml";
  Scene s;
  try {
    s = parse_scene(text, name);
  } catch (const SceneError&) {
    return 0;
  }
  const std::string canon = canonical_toml(s);
  try {
    const std::string again = canonical_toml(parse_scene(canon, name));
    static const bool strict = std::getenv("HOPPER_FUZZ_STRICT_CANON") != nullptr;
    if (strict && again != canon) {
      std::fprintf(stderr, "canonical_toml is not a fixed point:\n--- first\n%s\n--- second\n%s\n", canon.c_str(),
                   again.c_str());
      std::abort();
    }
  } catch (const SceneError& e) {
    std::fprintf(stderr, "the canonical form of an accepted scene is refused: %s\n%s\n", e.what(), canon.c_str());
    std::abort();
  }
  return 0;
}
