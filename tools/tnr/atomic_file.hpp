#pragma once
// A file replaced whole or not at all: written to FILE.tmp, then renamed over FILE (a reader
// never sees half of it; a failed write leaves the old file). For the tools' small outputs
// (meta.json, envelope rows and models); maps have their own (mapping::MapWriter).
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace tnr::tools {

inline bool write_file_atomically(const std::filesystem::path& file, const std::string& text, std::string& error) {
  std::filesystem::path temp = file;
  temp += ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      error = "cannot write " + temp.string();
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, file, ec);
  if (ec) {
    error = "cannot rename " + temp.string() + " to " + file.string() + ": " + ec.message();
    return false;
  }
  return true;
}

}  // namespace tnr::tools
