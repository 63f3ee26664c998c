#pragma once
// Writing scans as files: CSV (a header row, then one row per point in firing order) or
// binary little-endian PLY with the same fields.
#include <filesystem>
#include <string>

#include "tnr/firmware_iface/scan.hpp"

namespace tnr::tools {

enum class ScanFileFormat { Csv, Ply };

// The CSV header (and the PLY property order).
inline constexpr const char* kScanCsvHeader = "x,y,z,intensity,laser,ring,azimuth_deg,distance,time_s,return";

// scan_000123.csv / .ply
std::string scan_file_name(std::uint64_t index, ScanFileFormat format);

// Writes the scan; false with `error` set if the file cannot be written.
bool write_scan_file(const fw::Scan& scan, const std::filesystem::path& file, ScanFileFormat format,
                     std::string& error);

}  // namespace tnr::tools
