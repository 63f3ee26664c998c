// config/icp.yaml -> loc::IcpConfig + loc::LocalisesConfig (validated; errors name file and key).
#include "tnr/icp_settings.hpp"

#include <cstdint>

#include "tnr/config/config_file.hpp"

namespace tnr::tools {

namespace {
constexpr double kBig = 1e6;
}

IcpSettings load_icp_settings(const std::filesystem::path& file) {
  auto cfg = config::ConfigFile::load(file);
  config::Section& root = cfg.root();
  IcpSettings s;
  s.file = file;
  s.preset = root.choice("preset", "custom", {"custom", "seed000"});
  const loc::IcpConfig d = s.preset == "seed000" ? loc::seed000_preset() : loc::IcpConfig{};
  loc::IcpConfig& c = s.icp;
  c = d;
  if (auto in = root.optional_child("input")) {
    s.voxel_m = in->real("voxel", s.preset == "seed000" ? 0.0 : 0.25, 0.0, 10.0);
    // The voxel key's cells repeat every 2^19 along x (VoxelGrid): below 1 mm (524 m) two
    // points of one scan (up to 260 m across) could share a voxel; at 1e-8 m every point piled
    // into the key's edge cells and ICP "converged" on 195 points.
    if (s.voxel_m > 0 && s.voxel_m < 0.001)
      in->error("voxel", "at least 0.001 m, or 0 to turn the grid off (the voxel key repeats every 2^19 cells: "
                         "524 m at 1 mm, and a scan is up to 260 m across)");
    in->finish();
  } else if (s.preset == "seed000") {
    s.voxel_m = 0.0;
  }
  if (auto r = root.optional_child("registration")) {
    const std::string metric =
        r->choice("metric", std::string(loc::to_string(d.metric)), {"point_to_plane", "point_to_point", "gicp"});
    c.metric = metric == "point_to_point" ? loc::ErrorMetric::PointToPoint
               : metric == "gicp"         ? loc::ErrorMetric::Gicp
                                          : loc::ErrorMetric::PointToPlane;
    c.class_aware = r->flag("class_aware", d.class_aware);
    c.max_iterations = static_cast<int>(r->integer("max_iterations", d.max_iterations, 1, 1000));
    c.translation_epsilon_m = r->real("translation_epsilon", d.translation_epsilon_m, 0.0, 1.0);
    c.rotation_epsilon_rad = r->real("rotation_epsilon", d.rotation_epsilon_rad, 0.0, 1.0);
    c.lm_lambda = r->real("lm_lambda", d.lm_lambda, 0.0, 1e3);
    c.coarse_stride = static_cast<int>(r->integer("coarse_stride", d.coarse_stride, 1, 64));
    c.coarse_min_points = static_cast<std::size_t>(
        r->integer("coarse_min_points", static_cast<std::int64_t>(d.coarse_min_points), 0, 100000000));
    c.coarse_switch_m = r->real("coarse_switch", d.coarse_switch_m, 0.0, 10.0);
    c.coarse_switch_rad = r->real("coarse_switch_angle", d.coarse_switch_rad, 0.0, 3.2);
    r->finish();
  }
  if (auto r = root.optional_child("sampling")) {
    c.reading_fraction = r->real("reading_fraction", d.reading_fraction, 1e-3, 1.0);
    c.reference_fraction = r->real("reference_fraction", d.reference_fraction, 1e-3, 1.0);
    c.seed = static_cast<std::uint64_t>(r->integer("seed", static_cast<std::int64_t>(d.seed), 0, INT64_MAX));
    r->finish();
  }
  if (auto r = root.optional_child("rejection")) {
    c.max_correspondence_distance_m = r->real("max_correspondence_distance", d.max_correspondence_distance_m, 1e-3, kBig);
    c.trim_ratio = r->real("trim_ratio", d.trim_ratio, 0.05, 1.0);
    c.max_normal_angle_rad = r->real("max_normal_angle", d.max_normal_angle_rad, 0.0, 3.2);
    const std::string k = r->choice("kernel", std::string(loc::to_string(d.kernel)), {"none", "huber", "cauchy", "tukey"});
    c.kernel = k == "huber"    ? loc::RobustKernel::Huber
               : k == "cauchy" ? loc::RobustKernel::Cauchy
               : k == "tukey"  ? loc::RobustKernel::Tukey
                               : loc::RobustKernel::None;
    c.kernel_scale_m = r->real("kernel_scale", d.kernel_scale_m, 1e-4, 100.0);
    c.min_points = static_cast<std::size_t>(r->integer("min_points", static_cast<std::int64_t>(d.min_points), 6, 1000000));
    c.min_correspondences = static_cast<std::size_t>(
        r->integer("min_correspondences", static_cast<std::int64_t>(d.min_correspondences), 6, 1000000));
    r->finish();
  }
  if (auto r = root.optional_child("normals")) {
    c.normal_method = r->choice("method", std::string(loc::to_string(d.normal_method)), {"radius", "knn"}) == "knn"
                          ? loc::NormalMethod::Knn
                          : loc::NormalMethod::Radius;
    c.normal_neighbours = static_cast<int>(r->integer("neighbours", d.normal_neighbours, 3, 32));
    c.normal_radius_m = r->real("radius", d.normal_radius_m, 0.01, 100.0);
    c.normal_min_points = static_cast<int>(r->integer("min_points", d.normal_min_points, 3, 100000));
    c.normal_min_spread = r->real("min_spread", d.normal_min_spread, 0.0, 1.0);
    c.normal_max_flatness = r->real("max_flatness", d.normal_max_flatness, 0.0, 1.0);
    r->finish();
  }
  if (auto r = root.optional_child("mahalanobis")) {
    c.mahalanobis = r->flag("enabled", d.mahalanobis);
    c.point_noise_m = r->real("point_noise", d.point_noise_m, 1e-4, 10.0);
    r->finish();
  }
  if (auto r = root.optional_child("limits")) {
    c.max_translation_change_m = r->real("max_translation_change", d.max_translation_change_m, 0.0, kBig);
    c.max_rotation_change_rad = r->real("max_rotation_change", d.max_rotation_change_rad, 0.0, 3.2);
    c.degeneracy_ratio_min = r->real("degeneracy_ratio_min", d.degeneracy_ratio_min, 0.0, 1.0);
    r->finish();
  }
  if (auto r = root.optional_child("capacity")) {
    c.max_source_points = static_cast<std::size_t>(
        r->integer("max_source_points", static_cast<std::int64_t>(d.max_source_points), 100, 20000000));
    c.max_target_points = static_cast<std::size_t>(
        r->integer("max_target_points", static_cast<std::int64_t>(d.max_target_points), 100, 20000000));
    r->finish();
  }
  loc::LocalisesConfig& l = s.localises;
  if (auto r = root.optional_child("localises")) {
    l.x_m = r->real("x", l.x_m, 0.0, 100.0);
    l.y_m = r->real("y", l.y_m, 0.0, 100.0);
    l.theta_rad = r->real("theta", l.theta_rad, 0.0, 3.2);
    l.eps_pos_m = r->real("eps_pos", l.eps_pos_m, 0.0, 100.0);
    l.eps_angle_rad = r->real("eps_angle", l.eps_angle_rad, 0.0, 3.2);
    l.min_inlier_ratio = r->real("min_inlier_ratio", l.min_inlier_ratio, 0.0, 1.0);
    l.samples = static_cast<int>(r->integer("samples", l.samples, 1, 10000));
    l.threads = static_cast<int>(r->integer("threads", l.threads, 1, 256));
    l.seed = static_cast<std::uint64_t>(r->integer("seed", static_cast<std::int64_t>(l.seed), 0, INT64_MAX));
    l.stop_at_first_failure = r->flag("stop_at_first_failure", l.stop_at_first_failure);
    r->finish();
  }
  root.finish();
  return s;
}

}  // namespace tnr::tools
