// The ICP: target preparation (sub-sampling, normals, per-class kd-trees) and registration
// (Gauss-Newton / LM on SE(3), point-to-point or point-to-plane, class-aware per seed 002 eq. 4).
#include "tnr/localisation/icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "icp_internal.hpp"

namespace tnr::loc {

using mapping::FeatureCloud;
using mapping::PointClass;

std::string_view to_string(ErrorMetric m) noexcept {
  return m == ErrorMetric::PointToPoint ? "point_to_point" : "point_to_plane";
}
std::string_view to_string(RobustKernel k) noexcept {
  switch (k) {
    case RobustKernel::None: return "none";
    case RobustKernel::Huber: return "huber";
    case RobustKernel::Cauchy: return "cauchy";
    case RobustKernel::Tukey: return "tukey";
  }
  return "invalid";
}
std::string_view to_string(IcpStatus s) noexcept {
  switch (s) {
    case IcpStatus::Converged: return "converged";
    case IcpStatus::MaxIterations: return "max_iterations";
    case IcpStatus::TooFewPoints: return "too_few_points";
    case IcpStatus::TooFewCorrespondences: return "too_few_correspondences";
    case IcpStatus::Degenerate: return "degenerate";
    case IcpStatus::Diverged: return "diverged";
    case IcpStatus::Truncated: return "truncated";
    case IcpStatus::Ready: return "ready";
  }
  return "invalid";
}

IcpConfig seed000_preset() noexcept {
  IcpConfig c;
  c.metric = ErrorMetric::PointToPlane;
  c.reading_fraction = 0.15;
  c.reference_fraction = 0.25;
  c.trim_ratio = 0.90;
  c.max_normal_angle_rad = 0.79;
  c.max_iterations = 40;
  c.max_correspondence_distance_m = 1e3;  // libpointmatcher's chain had no distance limit
  c.translation_epsilon_m = 1e-3;         // its differential transformation checker: 0.001
  c.rotation_epsilon_rad = 1e-3;
  return c;
}

namespace detail {
bool fit_normal(const Eigen::Vector3f* const* pts, int n, Eigen::Vector3f& normal) noexcept {
  if (n < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) mean += pts[i]->cast<double>();
  mean /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = pts[i]->cast<double>() - mean;
    C.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  if (!(es.eigenvalues()(1) > 1e-12)) return false;  // a line or a point: no plane
  normal = es.eigenvectors().col(0).cast<float>().normalized();
  return normal.allFinite();
}
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// IcpTarget

IcpTarget::IcpTarget(const IcpConfig& config) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  const std::size_t cap = config.max_target_points;
  impl_->points.reserve(cap);
  impl_->normals.reserve(cap);
  impl_->variances.reserve(cap);
  impl_->classes.reserve(cap);
}
IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;
bool IcpTarget::ready() const noexcept { return impl_->ready; }
std::size_t IcpTarget::size() const noexcept { return impl_->size; }
const IcpConfig& IcpTarget::config() const noexcept { return impl_->config; }

IcpStatus IcpTarget::build(const FeatureCloud& reference, std::uint64_t seed) noexcept {
  Impl& m = *impl_;
  m.ready = false;
  m.size = 0;
  for (auto& t : m.trees) t.reset();
  try {
    const IcpConfig& c = m.config;
    const std::size_t n_in = reference.size();
    const bool truncated = n_in > c.max_target_points;
    const std::size_t n = std::min(n_in, c.max_target_points);
    if (n < c.min_points) return IcpStatus::TooFewPoints;
    auto in_pts = reference.points().subspan(0, n);
    auto in_cls = reference.classes().subspan(0, n);
    auto in_var = reference.variances().subspan(0, n);

    // Normals from the full reference (all classes: the geometry does not care), k neighbours.
    std::vector<Eigen::Vector3f> all_normals(n, Eigen::Vector3f::Zero());
    std::vector<std::uint8_t> has_normal(n, 0);
    const bool need_normals = c.metric == ErrorMetric::PointToPlane || c.max_normal_angle_rad < std::numbers::pi;
    if (need_normals) {
      detail::CloudAdaptor all{in_pts.data(), n};
      detail::KdTree tree(3, all, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      const int k = std::clamp(c.normal_neighbours, 3, 64);
      std::array<std::uint32_t, 64> idx{};
      std::array<float, 64> d2{};
      std::array<const Eigen::Vector3f*, 64> nb{};
      for (std::size_t i = 0; i < n; ++i) {
        nanoflann::KNNResultSet<float, std::uint32_t> rs(static_cast<std::size_t>(k));
        rs.init(idx.data(), d2.data());
        tree.findNeighbors(rs, in_pts[i].data(), nanoflann::SearchParams());
        const int got = static_cast<int>(rs.size());
        for (int j = 0; j < got; ++j) nb[static_cast<std::size_t>(j)] = &in_pts[idx[static_cast<std::size_t>(j)]];
        Eigen::Vector3f nrm;
        if (detail::fit_normal(nb.data(), got, nrm)) {
          all_normals[i] = nrm;
          has_normal[i] = 1;
        }
      }
    }

    // Sub-sample (Bernoulli, seeded) and group by bucket.
    detail::Rng rng(detail::mix_seed(seed, 0x7A11));
    const std::uint64_t thr = detail::keep_threshold(c.reference_fraction);
    std::vector<std::uint32_t> kept;
    kept.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool keep = thr == ~0ull || rng.next() <= thr;
      if (!keep) continue;
      if (c.metric == ErrorMetric::PointToPlane && !has_normal[i]) continue;  // unusable for the metric
      kept.push_back(static_cast<std::uint32_t>(i));
    }
    if (kept.size() < c.min_points) return IcpStatus::TooFewPoints;
    const auto bucket_of = [&](std::size_t i) { return c.class_aware ? mapping::index_of(in_cls[i]) : std::size_t{0}; };
    std::array<std::size_t, mapping::kPointClassCount> counts{};
    for (std::uint32_t i : kept) {
      const std::size_t b = bucket_of(i);
      if (b >= mapping::kPointClassCount) return IcpStatus::TooFewPoints;  // invalid class value
      ++counts[b];
    }
    m.offset[0] = 0;
    for (std::size_t b = 0; b < mapping::kPointClassCount; ++b) m.offset[b + 1] = m.offset[b] + counts[b];
    m.points.resize(kept.size());
    m.normals.resize(kept.size());
    m.variances.resize(kept.size());
    m.classes.resize(kept.size());
    std::array<std::size_t, mapping::kPointClassCount> fill{};
    for (std::size_t b = 0; b < mapping::kPointClassCount; ++b) fill[b] = m.offset[b];
    for (std::uint32_t i : kept) {
      const std::size_t j = fill[bucket_of(i)]++;
      m.points[j] = in_pts[i];
      m.normals[j] = all_normals[i];
      m.variances[j] = in_var[i];
      m.classes[j] = in_cls[i];
    }
    for (std::size_t b = 0; b < mapping::kPointClassCount; ++b) {
      m.adaptors[b] = detail::CloudAdaptor{m.points.data() + m.offset[b], counts[b]};
      if (counts[b] > 0)
        m.trees[b] = std::make_unique<detail::KdTree>(3, m.adaptors[b], nanoflann::KDTreeSingleIndexAdaptorParams(10));
    }
    m.size = kept.size();
    m.ready = true;
    return truncated ? IcpStatus::Truncated : IcpStatus::Ready;
  } catch (...) {
    m.ready = false;
    m.size = 0;
    return IcpStatus::TooFewPoints;
  }
}

// ---------------------------------------------------------------------------------------------
// Icp

struct Icp::Impl {
  IcpConfig config;
  // Per sampled source point.
  std::vector<std::uint32_t> sample;
  std::vector<Eigen::Vector3f> src_normal;
  std::vector<std::uint8_t> src_has_normal;
  // Per correspondence.
  std::vector<std::uint32_t> pair_src, pair_tgt;
  std::vector<float> pair_d2, scratch;
  // Source neighbourhoods for the normal-angle filter: cell hash + linked lists.
  detail::CellHash cells;
  std::vector<std::uint32_t> next;
  // Source normals for the sampled points: neighbours within normal_radius_m among all source points.
  void source_normals(std::span<const Eigen::Vector3f> pts, std::size_t n_sample) noexcept;
};

Icp::Icp(const IcpConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  const std::size_t cap = config.max_source_points;
  m.sample.resize(cap);
  m.src_normal.resize(cap);
  m.src_has_normal.resize(cap);
  m.pair_src.resize(cap);
  m.pair_tgt.resize(cap);
  m.pair_d2.resize(cap);
  m.scratch.resize(cap);
  if (config.max_normal_angle_rad < std::numbers::pi) {
    m.cells.reserve(cap);
    m.next.resize(cap);
  }
}
Icp::~Icp() = default;
Icp::Icp(Icp&&) noexcept = default;
Icp& Icp::operator=(Icp&&) noexcept = default;
const IcpConfig& Icp::config() const noexcept { return impl_->config; }

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

double kernel_weight(RobustKernel k, double r, double s) noexcept {
  const double a = std::abs(r);
  switch (k) {
    case RobustKernel::None: return 1.0;
    case RobustKernel::Huber: return a <= s ? 1.0 : s / a;
    case RobustKernel::Cauchy: return 1.0 / (1.0 + (r / s) * (r / s));
    case RobustKernel::Tukey: {
      if (a >= s) return 0.0;
      const double u = 1.0 - (r / s) * (r / s);
      return u * u;
    }
  }
  return 1.0;
}

// exp of a left perturbation [t, w] applied to T.
Eigen::Isometry3d apply_update(const Vec6& d, const Eigen::Isometry3d& T) noexcept {
  const Eigen::Vector3d w = d.tail<3>();
  const double angle = w.norm();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (angle > 1e-12) R = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = R;
  D.translation() = d.head<3>();
  Eigen::Isometry3d out = D * T;
  // Re-orthonormalise (keeps R a rotation over many updates).
  const Eigen::Quaterniond q(out.rotation());
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

}  // namespace


IcpResult Icp::align(const IcpTarget& target, const FeatureCloud& source, const Eigen::Isometry3d& init,
                     std::uint64_t seed) noexcept {
  Impl& m = *impl_;
  const IcpConfig& c = m.config;
  const IcpTarget::Impl& t = target.impl();
  IcpResult res;
  res.T_target_source = init;
  if (!t.ready || t.size < c.min_points) return res;  // TooFewPoints
  const std::size_t n_src = std::min(source.size(), m.sample.size());
  if (n_src < c.min_points) return res;
  const auto pts = source.points().subspan(0, n_src);
  const auto cls = source.classes().subspan(0, n_src);
  const auto var = source.variances().subspan(0, n_src);
  const bool class_aware = t.config.class_aware;
  const bool plane = c.metric == ErrorMetric::PointToPlane;
  const bool normal_filter = c.max_normal_angle_rad < std::numbers::pi && !m.next.empty();
  const float cos_max = static_cast<float>(std::cos(std::min(c.max_normal_angle_rad, std::numbers::pi)));

  // Random sub-sampling of the reading.
  std::size_t ns = 0;
  {
    detail::Rng rng(detail::mix_seed(seed, 0x5EAD));
    const std::uint64_t thr = detail::keep_threshold(c.reading_fraction);
    for (std::size_t i = 0; i < n_src; ++i)
      if (thr == ~0ull || rng.next() <= thr) m.sample[ns++] = static_cast<std::uint32_t>(i);
  }
  if (ns < c.min_points) return res;
  if (normal_filter) m.source_normals(pts, ns);

  const double dmax2 = c.max_correspondence_distance_m * c.max_correspondence_distance_m;
  const double noise2 = c.point_noise_m * c.point_noise_m;
  Eigen::Isometry3d T = init;
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  double sum_r2 = 0, sum_wr2 = 0;
  std::size_t kept = 0;
  bool converged = false;
  int it = 0;
  for (; it < c.max_iterations; ++it) {
    const Eigen::Matrix3f Rf = T.linear().cast<float>();
    const Eigen::Vector3f tf = T.translation().cast<float>();
    // 1. Correspondences.
    std::size_t np = 0;
    for (std::size_t s = 0; s < ns; ++s) {
      const std::uint32_t i = m.sample[s];
      const std::size_t b = class_aware ? mapping::index_of(cls[i]) : 0;
      if (b >= mapping::kPointClassCount || !t.trees[b]) continue;
      const Eigen::Vector3f q = Rf * pts[i] + tf;
      std::uint32_t j = 0;
      float d2 = 0;
      nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
      rs.init(&j, &d2);
      t.trees[b]->findNeighbors(rs, q.data(), nanoflann::SearchParams());
      if (rs.size() == 0 || d2 > dmax2) continue;
      const std::uint32_t jt = static_cast<std::uint32_t>(t.offset[b]) + j;
      if (normal_filter) {
        if (!m.src_has_normal[s]) continue;
        if (t.normals[jt].squaredNorm() > 0.5f &&
            std::abs((Rf * m.src_normal[s]).dot(t.normals[jt])) < cos_max)
          continue;
      }
      m.pair_src[np] = static_cast<std::uint32_t>(s);
      m.pair_tgt[np] = jt;
      m.pair_d2[np] = d2;
      ++np;
    }
    // 2. Trimming: keep the trim_ratio closest.
    float d2_limit = std::numeric_limits<float>::infinity();
    if (c.trim_ratio < 1.0 && np > 0) {
      std::copy_n(m.pair_d2.begin(), np, m.scratch.begin());
      const auto k = static_cast<std::size_t>(std::floor(c.trim_ratio * static_cast<double>(np)));
      const std::size_t kk = std::min(std::max<std::size_t>(k, 1), np) - 1;
      std::nth_element(m.scratch.begin(), m.scratch.begin() + static_cast<std::ptrdiff_t>(kk),
                       m.scratch.begin() + static_cast<std::ptrdiff_t>(np));
      d2_limit = m.scratch[kk];
    }
    // 3. Normal equations.
    H.setZero();
    g.setZero();
    sum_r2 = 0;
    sum_wr2 = 0;
    kept = 0;
    const Eigen::Matrix3d R = T.linear();
    for (std::size_t k = 0; k < np; ++k) {
      if (m.pair_d2[k] > d2_limit) continue;
      const std::uint32_t i = m.sample[m.pair_src[k]];
      const std::uint32_t j = m.pair_tgt[k];
      const Eigen::Vector3d p = T * pts[i].cast<double>();
      const Eigen::Vector3d q = t.points[j].cast<double>();
      const Eigen::Vector3d e = p - q;
      if (plane) {
        const Eigen::Vector3d nq = t.normals[j].cast<double>();
        const double r = nq.dot(e);
        double w = kernel_weight(c.kernel, r, c.kernel_scale_m);
        if (c.mahalanobis) {
          // Var(r) = n^T (R S_p R^T + S_q) n, S = noise^2 I + var_z e_z e_z^T; normalised by noise^2.
          const double nz_src = (R.transpose() * nq).z();
          const double s2 = 2 * noise2 + static_cast<double>(var[i]) * nz_src * nz_src +
                            static_cast<double>(t.variances[j]) * nq.z() * nq.z();
          w *= 2 * noise2 / s2;
        }
        Vec6 J;
        J.head<3>() = nq;
        J.tail<3>() = p.cross(nq);
        H.noalias() += w * J * J.transpose();
        g.noalias() += w * r * J;
        sum_r2 += r * r;
        sum_wr2 += w * r * r;
      } else {
        const double r = e.norm();
        double w = kernel_weight(c.kernel, r, c.kernel_scale_m);
        Eigen::Matrix<double, 3, 6> J;
        J.leftCols<3>().setIdentity();
        J(0, 3) = 0;     J(0, 4) = p.z();  J(0, 5) = -p.y();
        J(1, 3) = -p.z(); J(1, 4) = 0;     J(1, 5) = p.x();
        J(2, 3) = p.y(); J(2, 4) = -p.x(); J(2, 5) = 0;
        Eigen::Matrix3d W = Eigen::Matrix3d::Identity() * w;
        if (c.mahalanobis) {
          const Eigen::Vector3d rz = R.col(2);
          Eigen::Matrix3d S = 2 * noise2 * Eigen::Matrix3d::Identity() +
                              static_cast<double>(var[i]) * rz * rz.transpose();
          S(2, 2) += static_cast<double>(t.variances[j]);
          W = w * 2 * noise2 * S.inverse();
        }
        H.noalias() += J.transpose() * W * J;
        g.noalias() += J.transpose() * (W * e);
        sum_r2 += e.squaredNorm();
        sum_wr2 += e.dot(W * e);
      }
      ++kept;
    }
    if (kept < c.min_correspondences) {
      res.status = IcpStatus::TooFewCorrespondences;
      res.T_target_source = T;
      res.iterations = it + 1;
      res.correspondences = kept;
      res.inlier_ratio = static_cast<double>(kept) / static_cast<double>(ns);
      return res;
    }
    // 4. Solve and update.
    Mat6 A = H;
    if (c.lm_lambda > 0) A.diagonal() += c.lm_lambda * H.diagonal();
    const Vec6 d = A.ldlt().solve(-g);
    if (!d.allFinite()) {
      res.status = IcpStatus::Degenerate;
      res.T_target_source = T;
      res.iterations = it + 1;
      return res;
    }
    T = apply_update(d, T);
    if (d.head<3>().norm() < c.translation_epsilon_m && d.tail<3>().norm() < c.rotation_epsilon_rad) {
      converged = true;
      ++it;
      break;
    }
  }

  res.T_target_source = T;
  res.iterations = it;
  res.correspondences = kept;
  res.inlier_ratio = static_cast<double>(kept) / static_cast<double>(ns);
  res.residual = std::sqrt(sum_r2 / static_cast<double>(std::max<std::size_t>(kept, 1)));
  Eigen::SelfAdjointEigenSolver<Mat6> es(H);
  res.eigenvalues = es.eigenvalues();
  res.eigenvectors = es.eigenvectors();
  const double lmax = res.eigenvalues(5);
  res.degeneracy = lmax > 0 ? std::max(0.0, res.eigenvalues(0)) / lmax : 0.0;
  const double dof = plane ? static_cast<double>(kept) - 6.0 : 3.0 * static_cast<double>(kept) - 6.0;
  const double sigma2 = sum_wr2 / std::max(dof, 1.0);
  if (res.degeneracy > c.degeneracy_ratio_min) {
    // (J^T W J)^-1 from the eigen decomposition (exact and stable here).
    const Vec6 inv = res.eigenvalues.cwiseInverse();
    res.covariance = sigma2 * (res.eigenvectors * inv.asDiagonal() * res.eigenvectors.transpose());
  } else {
    res.covariance.setZero();
    for (int k = 0; k < 6; ++k) {
      const double l = res.eigenvalues(k);
      const double v = l > c.degeneracy_ratio_min * lmax && l > 0 ? sigma2 / l : std::numeric_limits<double>::infinity();
      if (std::isfinite(v)) res.covariance += v * res.eigenvectors.col(k) * res.eigenvectors.col(k).transpose();
    }
    // Unobservable directions: infinite variance on the diagonal entries they touch.
    for (int k = 0; k < 6; ++k) {
      const double l = res.eigenvalues(k);
      if (!(l > c.degeneracy_ratio_min * lmax && l > 0))
        for (int r = 0; r < 6; ++r)
          if (std::abs(res.eigenvectors(r, k)) > 1e-3) res.covariance(r, r) = std::numeric_limits<double>::infinity();
    }
  }

  // Final status.
  const Eigen::Isometry3d delta = init.inverse() * T;
  const double moved = delta.translation().norm();
  const double turned = Eigen::AngleAxisd(delta.rotation()).angle();
  if (!T.matrix().allFinite() || !std::isfinite(res.residual) || moved > c.max_translation_change_m ||
      turned > c.max_rotation_change_rad)
    res.status = IcpStatus::Diverged;
  else if (res.degeneracy <= c.degeneracy_ratio_min)
    res.status = IcpStatus::Degenerate;
  else
    res.status = converged ? IcpStatus::Converged : IcpStatus::MaxIterations;
  return res;
}

void Icp::Impl::source_normals(std::span<const Eigen::Vector3f> pts, std::size_t n_sample) noexcept {
  Impl& m = *this;
  const IcpConfig& c = m.config;
  const float r = static_cast<float>(c.normal_radius_m > 0 ? c.normal_radius_m : 1.0);
  const float inv = 1.0f / r;
  const float r2 = r * r;
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  m.cells.clear();
  const auto key_of = [&](const Eigen::Vector3f& p, int dx, int dy, int dz) {
    return detail::cell_key(static_cast<std::int64_t>(std::floor(p.x() * inv)) + dx,
                            static_cast<std::int64_t>(std::floor(p.y() * inv)) + dy,
                            static_cast<std::int64_t>(std::floor(p.z() * inv)) + dz);
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    bool inserted = false;
    std::uint32_t* head = m.cells.find_or_insert(key_of(pts[i], 0, 0, 0), kNone, inserted);
    if (!head) {
      m.next[i] = kNone;
      continue;
    }
    m.next[i] = *head;
    *head = static_cast<std::uint32_t>(i);
  }
  const int k = std::clamp(c.normal_neighbours, 3, 32);
  std::array<const Eigen::Vector3f*, 32> nb{};
  std::array<float, 32> nd{};
  for (std::size_t s = 0; s < n_sample; ++s) {
    const Eigen::Vector3f& p = pts[m.sample[s]];
    int got = 0;
    // Keep the k nearest within r (insertion into a small sorted array).
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint32_t* head = m.cells.find(key_of(p, dx, dy, dz));
          if (!head) continue;
          for (std::uint32_t j = *head; j != kNone; j = m.next[j]) {
            const float d2 = (pts[j] - p).squaredNorm();
            if (d2 > r2) continue;
            if (got == k && d2 >= nd[static_cast<std::size_t>(k - 1)]) continue;
            int pos = got < k ? got++ : k - 1;
            while (pos > 0 && nd[static_cast<std::size_t>(pos - 1)] > d2) {
              nd[static_cast<std::size_t>(pos)] = nd[static_cast<std::size_t>(pos - 1)];
              nb[static_cast<std::size_t>(pos)] = nb[static_cast<std::size_t>(pos - 1)];
              --pos;
            }
            nd[static_cast<std::size_t>(pos)] = d2;
            nb[static_cast<std::size_t>(pos)] = &pts[j];
          }
        }
    Eigen::Vector3f nrm;
    const bool ok = detail::fit_normal(nb.data(), got, nrm);
    m.src_has_normal[s] = ok ? 1 : 0;
    if (ok) m.src_normal[s] = nrm;
  }
}

}  // namespace tnr::loc
