// Bad input from a user: a scene, sweep or tolerance file, a pile, checkpoint or results
// file, a command-line value. The message names the file, the key and the limit; the
// command exits 2 and writes nothing.
#pragma once
#include <stdexcept>

namespace hopper {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace hopper
