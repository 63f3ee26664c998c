#pragma once
// The fuzz targets whose readers take only a path write each input to a file first.
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace tnr::fuzz {

// `data` written whole to `path`; false when the harness itself could not (the target aborts).
inline bool write_input(const char* path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

}  // namespace tnr::fuzz
