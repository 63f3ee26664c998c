#include "tnr/scan_files.hpp"

#include <cstdio>
#include <cstring>
#include <memory>

namespace tnr::tools {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

bool write_csv(const fw::Scan& scan, std::FILE* f) {
  std::fprintf(f, "%s\n", kScanCsvHeader);
  const double t0 = scan.info().start_time_s;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    std::fprintf(f, "%.6f,%.6f,%.6f,%u,%u,%u,%.4f,%.3f,%.7f,%s\n", static_cast<double>(scan.x()[i]),
                 static_cast<double>(scan.y()[i]), static_cast<double>(scan.z()[i]), scan.intensity()[i],
                 scan.laser()[i], scan.ring()[i], static_cast<double>(scan.azimuth_deg()[i]),
                 static_cast<double>(scan.distance()[i]), t0 + static_cast<double>(scan.time_offset()[i]),
                 fw::to_string(scan.ret()[i]));
  }
  return std::ferror(f) == 0;
}

template <class T>
void put(std::FILE* f, T v) {
  std::fwrite(&v, sizeof v, 1, f);  // x86-64 and aarch64 are little-endian, as the header says
}

bool write_ply(const fw::Scan& scan, std::FILE* f) {
  std::fprintf(f,
               "ply\nformat binary_little_endian 1.0\ncomment tnr scan %llu\n"
               "element vertex %zu\n"
               "property float x\nproperty float y\nproperty float z\n"
               "property uchar intensity\nproperty uchar laser\nproperty uchar ring\n"
               "property float azimuth_deg\nproperty float distance\nproperty double time_s\n"
               "property uchar return\nend_header\n",
               static_cast<unsigned long long>(scan.info().sequence), scan.size());
  const double t0 = scan.info().start_time_s;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    put(f, scan.x()[i]);
    put(f, scan.y()[i]);
    put(f, scan.z()[i]);
    put(f, scan.intensity()[i]);
    put(f, scan.laser()[i]);
    put(f, scan.ring()[i]);
    put(f, scan.azimuth_deg()[i]);
    put(f, scan.distance()[i]);
    put(f, t0 + static_cast<double>(scan.time_offset()[i]));
    put(f, static_cast<std::uint8_t>(scan.ret()[i]));
  }
  return std::ferror(f) == 0;
}

}  // namespace

std::string scan_file_name(std::uint64_t index, ScanFileFormat format) {
  char name[64];
  std::snprintf(name, sizeof name, "scan_%06llu.%s", static_cast<unsigned long long>(index),
                format == ScanFileFormat::Csv ? "csv" : "ply");
  return name;
}

bool write_scan_file(const fw::Scan& scan, const std::filesystem::path& file, ScanFileFormat format,
                     std::string& error) {
  File f(std::fopen(file.c_str(), "wb"));
  if (!f) {
    error = "cannot write " + file.string() + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = format == ScanFileFormat::Csv ? write_csv(scan, f.get()) : write_ply(scan, f.get());
  if (!ok || std::fflush(f.get()) != 0) {
    error = "cannot write " + file.string() + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace tnr::tools
