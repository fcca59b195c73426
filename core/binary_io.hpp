// Little helpers for the binary state files (piles, checkpoints): raw little-endian
// values and length-prefixed vectors. Read errors throw, so a truncated file is refused.
#pragma once
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hopper::bin {

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& i, T& v) {
  if (!i.read(reinterpret_cast<char*>(&v), sizeof(T))) throw std::runtime_error("state file is truncated");
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put(o, std::uint64_t(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}
template <class T>
void get_vec(std::istream& i, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(i, n);
  if (n > (std::uint64_t(1) << 34) / sizeof(T)) throw std::runtime_error("state file is corrupt (vector size)");
  v.resize(n);
  if (!i.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(T))))
    throw std::runtime_error("state file is truncated");
}
inline void put_str(std::ostream& o, const std::string& s) {
  put(o, std::uint64_t(s.size()));
  o.write(s.data(), std::streamsize(s.size()));
}
inline void get_str(std::istream& i, std::string& s) {
  std::uint64_t n = 0;
  get(i, n);
  if (n > (1u << 30)) throw std::runtime_error("state file is corrupt (string size)");
  s.resize(n);
  if (!i.read(s.data(), std::streamsize(n))) throw std::runtime_error("state file is truncated");
}
inline void expect_magic(std::istream& i, const std::string& magic) {
  std::string m(magic.size(), '\0');
  if (!i.read(m.data(), std::streamsize(m.size())) || m != magic)
    throw std::runtime_error("not a " + magic + " state file (wrong magic or version)");
}

}  // namespace hopper::bin
