// Little helpers for the binary state files (piles, checkpoints): raw little-endian
// values and length-prefixed vectors. Read errors throw std::runtime_error, so a truncated
// or corrupt file is refused with a message instead of a crash.
//
// Reads never allocate without bound: a claimed vector or string length is checked against
// the bytes left in the stream before anything is resized (a corrupt length of 2^60 fails
// at once, it does not try to allocate). Streams that cannot seek (pipes) are read in
// bounded chunks instead, so memory still grows only with bytes actually present.
#pragma once
#include <algorithm>
#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace hopper::bin {

namespace detail {
inline std::string where(std::istream& i, const char* section) {
  std::string s = section ? std::string(": section ") + section : std::string();
  i.clear();  // tellg fails on a stream with failbit set
  const auto pos = i.tellg();
  if (pos >= 0) s += " (at byte " + std::to_string(std::streamoff(pos)) + ")";
  return s;
}
}  // namespace detail

// Bytes between the read position and the end, or nothing for a stream that cannot seek.
inline std::optional<std::uint64_t> bytes_left(std::istream& i) {
  if (!i) return std::nullopt;
  const auto pos = i.tellg();
  if (pos < 0) return std::nullopt;
  i.seekg(0, std::ios::end);
  const auto end = i.tellg();
  i.seekg(pos);
  if (end < 0 || !i) {
    i.clear();
    i.seekg(pos);
    return std::nullopt;
  }
  return std::uint64_t(end - pos);
}

// Throws unless `count` records of `bytes_each` bytes can still be read: for readers that
// allocate per record (the Box2D grains) before reading them.
inline void require_records(std::istream& i, std::uint64_t count, std::uint64_t bytes_each, const char* section) {
  const auto left = bytes_left(i);
  if (bytes_each > 0 && left && count > *left / bytes_each)
    throw std::runtime_error("state file is truncated" + detail::where(i, section) + ": " + std::to_string(count) +
                             " records of " + std::to_string(bytes_each) + " bytes are claimed, " +
                             std::to_string(*left) + " bytes are left");
}

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& i, T& v, const char* section = nullptr) {
  if (!i.read(reinterpret_cast<char*>(&v), sizeof(T)))
    throw std::runtime_error("state file is truncated" + detail::where(i, section));
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put(o, std::uint64_t(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}

// Reads `n` elements into `v` (a vector<T> or a string), after checking they are there.
template <class C>
void get_elements(std::istream& i, C& v, std::uint64_t n, const char* section) {
  using T = typename C::value_type;
  const auto left = bytes_left(i);
  if (left) {
    if (n > *left / sizeof(T))
      throw std::runtime_error("state file is truncated" + detail::where(i, section) + ": " + std::to_string(n) +
                               " elements of " + std::to_string(sizeof(T)) + " bytes are claimed, " +
                               std::to_string(*left) + " bytes are left");
    v.resize(std::size_t(n));
    if (n > 0 && !i.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(T))))
      throw std::runtime_error("state file is truncated" + detail::where(i, section));
    return;
  }
  // Not seekable: grow in chunks of at most 1 MiB, as the bytes arrive.
  constexpr std::uint64_t chunk = (std::uint64_t(1) << 20) / sizeof(T);
  v.clear();
  for (std::uint64_t done = 0; done < n;) {
    const std::uint64_t k = std::min(chunk, n - done);
    v.resize(std::size_t(done + k));
    if (!i.read(reinterpret_cast<char*>(v.data() + done), std::streamsize(k * sizeof(T))))
      throw std::runtime_error("state file is truncated" + detail::where(i, section));
    done += k;
  }
}

template <class T>
void get_vec(std::istream& i, std::vector<T>& v, const char* section = nullptr) {
  std::uint64_t n = 0;
  get(i, n, section);
  get_elements(i, v, n, section);
}
inline void put_str(std::ostream& o, const std::string& s) {
  put(o, std::uint64_t(s.size()));
  o.write(s.data(), std::streamsize(s.size()));
}
inline void get_str(std::istream& i, std::string& s, const char* section = nullptr) {
  std::uint64_t n = 0;
  get(i, n, section);
  get_elements(i, s, n, section);
}
inline void expect_magic(std::istream& i, const std::string& magic) {
  std::string m(magic.size(), '\0');
  if (!i.read(m.data(), std::streamsize(m.size())) || m != magic)
    throw std::runtime_error("not a " + magic + " state file (wrong magic or version)");
}

}  // namespace hopper::bin
