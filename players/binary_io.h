// A little binary writer and reader for the resume and replay files: plain values, arrays and
// length-prefixed sections appended to a std::string, read back with bounds checks. Native
// byte order (the files are resumed on the machine that wrote them).
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace uavarena::binary {

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
void put_array(std::string& out, const T* data, size_t count) {
  out.append(reinterpret_cast<const char*>(data), count * sizeof(T));
}
inline void put_section(std::string& out, const std::string& bytes) {
  put<uint64_t>(out, bytes.size());
  out += bytes;
}

// Throws std::runtime_error when fewer than `bytes` remain.
inline void need(const char* data, const char* end, size_t bytes) {
  if (static_cast<size_t>(end - data) < bytes) throw std::runtime_error("unexpected end of data");
}
template <typename T>
T get(const char*& data, const char* end) {
  need(data, end, sizeof(T));
  T value;
  std::memcpy(&value, data, sizeof(T));
  data += sizeof(T);
  return value;
}
template <typename T>
void get_array(const char*& data, const char* end, T* out, size_t count) {
  need(data, end, count * sizeof(T));
  std::memcpy(out, data, count * sizeof(T));
  data += count * sizeof(T);
}
inline std::string get_section(const char*& data, const char* end) {
  uint64_t size = get<uint64_t>(data, end);
  need(data, end, size);
  std::string bytes(data, size);
  data += size;
  return bytes;
}

}  // namespace uavarena::binary
