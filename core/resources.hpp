// Where hopper's data lives: the Python figures package (hopperplot), the tolerance sets
// and the scenes. One lookup, in this order:
//   1. $HOPPER_DATA_DIR, when set (an installed share folder or a source tree);
//   2. BIN/../share/hopper next to the running binary (/proc/self/exe), so an installed
//      prefix works wherever it is copied or unpacked;
//   3. the source tree this binary was built from (kSourceDir): a hopper run from build/.
// Installed layout: python/hopperplot, tolerances/*.toml, scenes/*.toml. Source layout:
// scripts/hopperplot, data/tolerances/*.toml, data/scenes/*.toml.
#pragma once
#include <filesystem>
#include <string>

namespace hopper {

struct DataDir {
  std::filesystem::path root;        // the folder found
  std::filesystem::path python;      // holds hopperplot/: the PYTHONPATH of `hopper plot`
  std::filesystem::path tolerances;  // NAME.toml: the tolerance sets of `hopper compare`
  std::filesystem::path scenes;      // NAME.toml: the shipped scenes
  std::string origin;                // which rule found it: "HOPPER_DATA_DIR", "installed", "source tree"
};

// Throws InputError when HOPPER_DATA_DIR is set but holds neither layout (a typo must not
// fall back silently to other data). Rules 2 and 3 do not throw: when neither is there the
// source-tree paths come back and the reader of a missing file names it.
DataDir data_dir();

}  // namespace hopper
