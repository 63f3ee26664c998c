#include "tnr/lidar_settings.hpp"

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <numbers>
#include <system_error>

#include "tnr/config/config_file.hpp"

namespace tnr::tools {
namespace {

using config::ConfigError;
using config::Section;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

drivers::Hdl32eCalibration load_ros_yaml(const std::filesystem::path& file) {
  auto cfg = config::ConfigFile::load(file);
  Section& root = cfg.root();
  root.integer("num_lasers", 32, 32, 32);
  root.real("distance_resolution", 0.002, 0.002, 0.002);
  drivers::Hdl32eCalibration cal;
  std::array<bool, 32> seen{};
  auto lasers = root.list("lasers");
  if (lasers.size() != 32) root.error("lasers", "expected 32 entries, got " + std::to_string(lasers.size()));
  for (Section& l : lasers) {
    const auto id = static_cast<std::size_t>(l.integer("laser_id", std::nullopt, 0, 31));
    if (seen[id]) l.error("laser_id", "laser " + std::to_string(id) + " appears twice");
    seen[id] = true;
    auto& c = cal.lasers[id];
    c.vertical_deg = l.real("vert_correction", std::nullopt, -1.5, 1.5) * kRadToDeg;
    c.rotation_deg = l.real("rot_correction", 0.0, -std::numbers::pi, std::numbers::pi) * kRadToDeg;
    c.distance_m = l.real("dist_correction", 0.0, -5.0, 5.0);
    // Corrections the HDL-32E does not use: accepted only as 0, never silently ignored.
    for (const char* unused : {"dist_correction_x", "dist_correction_y", "vert_offset_correction",
                               "horiz_offset_correction", "focal_distance", "focal_slope"})
      if (l.real(unused, 0.0, -1e9, 1e9) != 0.0) l.error(unused, "must be 0: tnr does not apply this correction");
    l.finish();
  }
  root.finish();
  return cal;
}

// VeloView's calibration (boost serialization XML): angles in degrees, distances in cm.
drivers::Hdl32eCalibration load_veloview_xml(const std::filesystem::path& file) {
  namespace pt = boost::property_tree;
  pt::ptree tree;
  try {
    pt::read_xml(file.string(), tree);
  } catch (const pt::xml_parser_error& e) {
    throw ConfigError(file.string(), "", std::string("not valid XML: ") + e.message() + " (line " +
                                             std::to_string(e.line()) + ")");
  }
  const auto db = tree.get_child_optional("boost_serialization.DB");
  if (!db) throw ConfigError(file.string(), "boost_serialization.DB", "missing: not a VeloView calibration");
  const auto points = db->get_child_optional("points_");
  if (!points) throw ConfigError(file.string(), "DB.points_", "missing: no per-laser entries");
  drivers::Hdl32eCalibration cal;
  std::array<bool, 32> seen{};
  for (const auto& [name, item] : *points) {
    if (name != "item") continue;
    const auto px = item.get_child_optional("px");
    if (!px) continue;
    const std::string key = "DB.points_.item.px";
    const auto number = [&](const char* field) {
      const auto v = px->get_optional<double>(field);
      if (!v || !std::isfinite(*v)) throw ConfigError(file.string(), key + "." + field, "expected a number");
      return *v;
    };
    const double id = number("id_");
    if (id < 0 || id >= 32) continue;  // the file also lists ids 32..63 (HDL-64 layout): unused
    const auto j = static_cast<std::size_t>(id);
    seen[j] = true;
    cal.lasers[j].vertical_deg = number("vertCorrection_");
    cal.lasers[j].rotation_deg = number("rotCorrection_");
    cal.lasers[j].distance_m = number("distCorrection_") * 0.01;
    for (const char* unused : {"distCorrectionX_", "distCorrectionY_", "vertOffsetCorrection_",
                               "horizOffsetCorrection_", "focalDistance_", "focalSlope_"})
      if (px->get_optional<double>(unused).value_or(0.0) != 0.0)
        throw ConfigError(file.string(), key + "." + unused, "must be 0: tnr does not apply this correction");
  }
  for (std::size_t j = 0; j < 32; ++j)
    if (!seen[j]) throw ConfigError(file.string(), "DB.points_", "laser " + std::to_string(j) + " is missing");
  return cal;
}

}  // namespace

drivers::Hdl32eCalibration load_calibration(const std::filesystem::path& file) {
  // The error_code overload: a name too long (or a loop of links) is a file that cannot be
  // opened, not a filesystem_error escaping the loader.
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw ConfigError(file.string(), "", "cannot open the file");
  const std::string ext = file.extension().string();
  drivers::Hdl32eCalibration cal = ext == ".xml" ? load_veloview_xml(file) : load_ros_yaml(file);
  if (const std::string why = cal.validate(); !why.empty()) throw ConfigError(file.string(), "lasers", why);
  return cal;
}

LidarSettings load_lidar_settings(const std::filesystem::path& file, const std::filesystem::path& shipped_dir) {
  auto cfg = config::ConfigFile::load(file);
  Section& root = cfg.root();
  LidarSettings s;
  s.file = file;

  if (auto sensor = root.optional_child("sensor")) {
    s.default_source = sensor->text("source", "udp://192.168.1.201:2368");
    s.source.receive_buffer_bytes =
        static_cast<int>(sensor->integer("receive_buffer_bytes", s.source.receive_buffer_bytes, 65536, 1 << 30));
    s.silence_timeout_s = sensor->real("silence_timeout_s", s.silence_timeout_s, 0.01, 60.0);
    sensor->finish();
  } else {
    s.default_source = "udp://192.168.1.201:2368";
  }

  s.calibration_file = root.has("calibration") ? root.path_to("calibration", std::nullopt)
                                               : shipped_dir / "hdl32e_calibration.yaml";
  s.decoder.calibration = load_calibration(s.calibration_file);

  if (auto d = root.optional_child("decoder")) {
    s.decoder.min_range_m = d->real("min_range", s.decoder.min_range_m, 0.0, 131.07);
    s.decoder.max_range_m = d->real("max_range", s.decoder.max_range_m, 0.0, 131.07);
    if (s.decoder.max_range_m <= s.decoder.min_range_m) d->error("max_range", "must be greater than min_range");
    const std::string mode = d->choice("return_mode", "auto", {"auto", "strongest", "last", "dual"});
    s.decoder.return_mode = mode == "auto"        ? drivers::ReturnModeSetting::Auto
                            : mode == "strongest" ? drivers::ReturnModeSetting::Strongest
                            : mode == "last"      ? drivers::ReturnModeSetting::Last
                                                  : drivers::ReturnModeSetting::Dual;
    s.decoder.firing_timing = d->choice("firing_timing", "sequential", {"sequential", "paired"}) == "sequential"
                                  ? drivers::FiringTiming::Sequential
                                  : drivers::FiringTiming::Paired;
    s.decoder.packet_stamp = d->choice("packet_stamp", "last_firing", {"last_firing", "first_firing"}) == "last_firing"
                                 ? drivers::PacketStamp::LastFiring
                                 : drivers::PacketStamp::FirstFiring;
    const std::string interp = d->choice("azimuth_interpolation", "exact", {"exact", "rounded", "none"});
    s.decoder.azimuth_interpolation = interp == "exact"     ? drivers::AzimuthInterpolation::Exact
                                      : interp == "rounded" ? drivers::AzimuthInterpolation::Rounded
                                                            : drivers::AzimuthInterpolation::None;
    d->finish();
  }
  if (auto a = root.optional_child("assembler")) {
    s.assembler.cut_azimuth_deg = a->real("cut_azimuth_deg", s.assembler.cut_azimuth_deg, 0.0, 360.0);
    s.assembler.min_rpm = a->real("min_rpm", s.assembler.min_rpm, 60.0, 1200.0);
    s.assembler.max_returns = static_cast<int>(a->integer("max_returns", s.assembler.max_returns, 1, 2));
    s.assembler.max_gap_s = a->real("max_gap_s", s.assembler.max_gap_s, 0.001, 10.0);
    s.assembler.point_clock = a->choice("point_clock", "sensor", {"sensor", "record"}) == "sensor"
                                  ? drivers::AssemblerSettings::PointClock::Sensor
                                  : drivers::AssemblerSettings::PointClock::Record;
    a->finish();
  }
  root.finish();
  return s;
}

}  // namespace tnr::tools
