// The ICP: target preparation (sub-sampling, normals, per-class kd-trees) and registration
// (Gauss-Newton / LM on SE(3), point-to-point or point-to-plane, class-aware per seed 002 eq. 4).
#include "tnr/localisation/icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

#include "icp_internal.hpp"

namespace tnr::loc {

using mapping::FeatureCloud;
using mapping::PointClass;

std::string_view to_string(ErrorMetric m) noexcept {
  switch (m) {
    case ErrorMetric::PointToPoint: return "point_to_point";
    case ErrorMetric::PointToPlane: return "point_to_plane";
    case ErrorMetric::Gicp: return "gicp";
  }
  return "invalid";
}
std::string_view to_string(NormalMethod m) noexcept { return m == NormalMethod::Knn ? "knn" : "radius"; }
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
  c.coarse_stride = 1;  // libpointmatcher iterated on one sample throughout
  return c;
}

namespace detail {

Geometry analyse(const Moments& m, const GeometryLimits& limits) noexcept {
  Geometry g;
  if (m.n < std::max(limits.min_points, 3)) return g;
  const double inv_n = 1.0 / m.n;
  const Eigen::Vector3d mean = m.sum.cast<double>() * inv_n;
  const Eigen::Matrix3d C = m.outer.cast<double>() * inv_n - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  if (!(l(2) > 1e-12) || !(l(1) > 1e-12)) return g;  // a point or a line: no surface
  if (l(1) < limits.min_spread * l(2)) return g;      // one ring (a line): the normal is not defined
  const Eigen::Matrix3d V = es.eigenvectors();
  if (!V.allFinite()) return g;
  g.has_cov = true;
  const Eigen::Vector3d eps(kGicpPlaneEpsilon, 1.0, 1.0);
  g.cov = (V * eps.asDiagonal() * V.transpose()).cast<float>();
  // A neighbourhood short of k (knn) is a surface only when it spans two directions.
  const bool normal_ok = m.n >= limits.full_neighbourhood || l(1) >= limits.partial_min_spread * l(2);
  if (normal_ok && std::max(l(0), 0.0) <= limits.max_flatness * l(1)) {
    g.normal = V.col(0).normalized().cast<float>();
    g.has_normal = g.normal.allFinite();
  }
  return g;
}

void NeighbourhoodIndex::build(const Eigen::Vector3f* pts, std::size_t n, float radius, int k) noexcept {
  pts_ = pts;
  n_ = std::min(n, next_.size());
  k_ = std::clamp(k, 0, 32);
  inv_ = 1.0f / radius;
  r2_ = radius * radius;
  n_cells_ = 0;
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  cells_.clear(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    bool inserted = false;
    std::uint32_t* head =
        cells_.find_or_insert(cell_key(coord(pts[i].x()), coord(pts[i].y()), coord(pts[i].z())), kNone, inserted);
    if (!head) {  // cannot happen below capacity; the point is simply left out
      next_[i] = kNone;
      continue;
    }
    if (inserted) occupied_[n_cells_++] = static_cast<std::uint32_t>(i);
    next_[i] = *head;
    *head = static_cast<std::uint32_t>(i);
  }
  // A cell's list runs from its last-inserted point: re-point each cell at its head.
  for (std::size_t c = 0; c < n_cells_; ++c) {
    const Eigen::Vector3f& p = pts[occupied_[c]];
    occupied_[c] = *cells_.find(cell_key(coord(p.x()), coord(p.y()), coord(p.z())));
  }
}

std::size_t NeighbourhoodIndex::gather(const Eigen::Vector3f& p) const noexcept {
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  const std::int64_t cx = coord(p.x()), cy = coord(p.y()), cz = coord(p.z());
  std::size_t count = 0;
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        const std::uint32_t* head = cells_.find(cell_key(cx + dx, cy + dy, cz + dz));
        if (!head) continue;
        for (std::uint32_t j = *head; j != kNone && count < block_x_.size(); j = next_[j]) {
          block_x_[count] = pts_[j].x();
          block_y_[count] = pts_[j].y();
          block_z_[count] = pts_[j].z();
          ++count;
        }
      }
  return count;
}

Moments NeighbourhoodIndex::radius_in_block(const Eigen::Vector3f& p, std::size_t count) const noexcept {
  Moments m;
  for (std::size_t j = 0; j < count; ++j) {
    const Eigen::Vector3f d(block_x_[j] - p.x(), block_y_[j] - p.y(), block_z_[j] - p.z());
    if (d.squaredNorm() <= r2_) m.add(d);
  }
  return m;
}

Moments NeighbourhoodIndex::knn_in_block(const Eigen::Vector3f& p, std::size_t count) const noexcept {
  const auto kk = static_cast<std::size_t>(k_);
  std::array<float, 32> nd{};
  std::array<std::uint32_t, 32> nb{};
  // All distances first (a loop the compiler vectorises), then the k smallest within the radius.
  const float px = p.x(), py = p.y(), pz = p.z();
  float* d2s = block_d2_.data();
  for (std::size_t j = 0; j < count; ++j) {
    const float dx = block_x_[j] - px, dy = block_y_[j] - py, dz = block_z_[j] - pz;
    d2s[j] = dx * dx + dy * dy + dz * dz;
  }
  // The candidates within half the radius, or within the radius when fewer than k are that close
  // (then the k nearest are among them either way); a branch-free pass, so that the insertion
  // below sees a few dozen candidates instead of hundreds.
  std::uint32_t* idx = block_idx_.data();
  std::size_t n = 0;
  const float half2 = 0.25f * r2_;
  for (std::size_t j = 0; j < count; ++j) {
    idx[n] = static_cast<std::uint32_t>(j);
    n += d2s[j] <= half2 ? 1 : 0;
  }
  if (n < kk) {
    n = 0;
    for (std::size_t j = 0; j < count; ++j) {
      idx[n] = static_cast<std::uint32_t>(j);
      n += d2s[j] <= r2_ ? 1 : 0;
    }
  }
  std::size_t got = 0;
  float worst = r2_;  // a candidate must beat this: the radius, then the k-th so far
  for (std::size_t c = 0; c < n; ++c) {
    const std::uint32_t j = idx[c];
    const float d2 = d2s[j];
    if (d2 > worst) continue;
    std::size_t pos = got < kk ? got++ : kk - 1;  // insertion into a small sorted array
    while (pos > 0 && nd[pos - 1] > d2) {
      nd[pos] = nd[pos - 1];
      nb[pos] = nb[pos - 1];
      --pos;
    }
    nd[pos] = d2;
    nb[pos] = j;
    if (got == kk) worst = std::min(worst, nd[kk - 1]);
  }
  Moments m;
  for (std::size_t j = 0; j < got; ++j) m.add(Eigen::Vector3f(block_x_[nb[j]] - px, block_y_[nb[j]] - py, block_z_[nb[j]] - pz));
  return m;
}

GeometryLimits limits_of(const IcpConfig& c) noexcept {
  GeometryLimits l;
  if (c.normal_method == NormalMethod::Radius) {
    l.min_points = c.normal_min_points;
    l.min_spread = static_cast<float>(c.normal_min_spread);
    l.max_flatness = static_cast<float>(c.normal_max_flatness);
  } else {
    // Knn: the classic estimate, no checks beyond "not a line", except for a far point with
    // fewer than k neighbours within the radius: it holds little more than its own ring, and a
    // plane through one ring tilts about it. Such a neighbourhood gives a normal only when it
    // passes the radius method's spread test. Without the test, point-to-plane with a 3 m gate
    // landed 4.7 cm / 1.4 deg from small_gicp's T on the real pair (1.6 cm with it); dropping
    // every short neighbourhood's normal, or taking the k nearest from 3 radii, were worse on
    // the simulated scenes (docs/icp.md). GICP covariances are not affected.
    l.full_neighbourhood = std::clamp(c.normal_neighbours, 1, 32);
    l.partial_min_spread = static_cast<float>(c.normal_min_spread);
  }
  return l;
}

}  // namespace detail

namespace {

// Seed 002 eq. (4) as used here: which target classes a source point of class `src` may match.
// Single-scan classes disagree between viewpoints, so Unknown/Above (no reliable class) match
// anything, the ground matches the ground, and vertical/gap/edge match their own class or a
// target point whose class is itself unreliable (Unknown/Above).
bool eq4_class_match(PointClass src, PointClass tgt) noexcept {
  switch (src) {
    case PointClass::Unknown:
    case PointClass::Above: return true;
    case PointClass::Traversable: return tgt == PointClass::Traversable;
    case PointClass::Vertical:
    case PointClass::Gap:
    case PointClass::Edge: return tgt == src || tgt == PointClass::Unknown || tgt == PointClass::Above;
  }
  return false;
}
// The target bucket (kd-tree) a source point of class `c` searches: 0 holds every point (and
// serves Unknown/Above sources, and everything when not class-aware); others by class index.
std::size_t match_bucket(bool class_aware, PointClass c) noexcept {
  if (!class_aware || c == PointClass::Unknown || c == PointClass::Above) return 0;
  return mapping::index_of(c);
}
bool bucket_accepts(bool class_aware, std::size_t b, PointClass tgt) noexcept {
  if (!class_aware || b == 0) return true;
  if (b == mapping::index_of(PointClass::Above)) return false;  // never searched (Above uses 0)
  return eq4_class_match(static_cast<PointClass>(b), tgt);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// IcpTarget

namespace {
// nanoflann leaf size of the correspondence trees (measured on the real pair: see BENCHMARKS.md).
constexpr std::size_t kLeafSize = 10;
}  // namespace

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

namespace {
std::uint64_t next_build_id() noexcept {
  static std::atomic<std::uint64_t> counter{0};  // ids only: no other state is shared
  return ++counter;
}
}  // namespace

IcpStatus IcpTarget::build(const FeatureCloud& reference, std::uint64_t seed) noexcept {
  Impl& m = *impl_;
  m.build_id = next_build_id();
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
    for (auto cl : in_cls)
      if (mapping::index_of(cl) >= mapping::kPointClassCount) return IcpStatus::TooFewPoints;  // invalid class

    // Neighbourhood geometry from the full reference (all classes: the geometry does not care).
    const bool gicp = c.metric == ErrorMetric::Gicp;
    const bool need_geometry = gicp || c.metric == ErrorMetric::PointToPlane || c.max_normal_angle_rad < std::numbers::pi;
    std::vector<detail::Geometry> geo(need_geometry ? n : 0);
    if (need_geometry) {
      const detail::GeometryLimits limits = detail::limits_of(c);
      // The same neighbourhoods as the source's (Icp::Impl::compute_source_geometry).
      detail::NeighbourhoodIndex index;
      index.reserve(n);
      const int k = c.normal_method == NormalMethod::Knn ? std::clamp(c.normal_neighbours, 1, 32) : 0;
      index.build(in_pts.data(), n, static_cast<float>(c.normal_radius_m), k);
      index.for_each_neighbourhood(nullptr, [&](std::uint32_t i, const detail::Moments& mo) {
        geo[i] = detail::analyse(mo, limits);
      });
    }

    // Sub-sample (Bernoulli, seeded); drop points the metric cannot use.
    detail::Rng rng(detail::mix_seed(seed, 0x7A11));
    const std::uint64_t thr = detail::keep_threshold(c.reference_fraction);
    std::vector<std::uint32_t> kept;
    kept.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool keep = thr == ~0ull || rng.next() <= thr;
      if (!keep) continue;
      if (c.metric == ErrorMetric::PointToPlane && !geo[i].has_normal) continue;
      if (gicp && !geo[i].has_cov) continue;
      kept.push_back(static_cast<std::uint32_t>(i));
    }
    if (kept.size() < c.min_points) return IcpStatus::TooFewPoints;
    // Buckets: what each source class may match (eq. 4 as in eq4_class_match); a target point
    // may sit in several buckets.
    const bool aware = c.class_aware;
    const std::size_t n_buckets = aware ? mapping::kPointClassCount : 1;
    std::array<std::size_t, mapping::kPointClassCount> counts{};
    for (std::size_t b = 0; b < n_buckets; ++b)
      for (std::uint32_t i : kept)
        if (bucket_accepts(aware, b, in_cls[i])) ++counts[b];
    m.offset[0] = 0;
    for (std::size_t b = 0; b < mapping::kPointClassCount; ++b) m.offset[b + 1] = m.offset[b] + counts[b];
    const std::size_t total = m.offset[mapping::kPointClassCount];
    m.points.resize(total);
    m.normals.resize(total);
    m.covs.resize(gicp ? total : 0);
    m.variances.resize(total);
    m.classes.resize(total);
    std::size_t j = 0;
    for (std::size_t b = 0; b < n_buckets; ++b)
      for (std::uint32_t i : kept) {
        if (!bucket_accepts(aware, b, in_cls[i])) continue;
        m.points[j] = in_pts[i];
        m.normals[j] = need_geometry ? geo[i].normal : Eigen::Vector3f::Zero();
        if (gicp) m.covs[j] = geo[i].cov;
        m.variances[j] = in_var[i];
        m.classes[j] = in_cls[i];
        ++j;
      }
    for (std::size_t b = 0; b < mapping::kPointClassCount; ++b) {
      m.adaptors[b] = detail::CloudAdaptor{m.points.data() + m.offset[b], counts[b]};
      if (counts[b] > 0)
        m.trees[b] = std::make_unique<detail::KdTree>(3, m.adaptors[b], nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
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

namespace {
constexpr std::uint32_t kNoPartner = 0xFFFFFFFFu;
// The last correspondence search of a source point: where it was, what it found (an index into
// all of the target's points), and how far it may move before the nearest can change.
struct Partner {
  Eigen::Vector3f query = Eigen::Vector3f::Zero();
  float margin2 = 0.0f;
  std::uint32_t target = kNoPartner, second = kNoPartner;  // its nearest and second nearest
};
}  // namespace

struct Icp::Impl {
  IcpConfig config;
  // Per sampled source point (index s into `sample`), and a per-point mark of the sample.
  std::vector<std::uint32_t> sample;
  std::vector<std::uint8_t> sampled;
  // Per source point (index i): its last correspondence search on the target `partners_for`
  // names (IcpTarget::Impl::build_id). A partner is a fact about the target alone (the nearest
  // to a position and the gap to the second), so it stays true across calls and across sources:
  // LOCALISES's P runs on one target converge to about the same pose, and each run's fine stage
  // then finds most of its pairs already known instead of searching the tree.
  std::vector<Partner> partners;
  std::uint64_t partners_for = 0;
  std::size_t partners_used = 0;  // entries [0, partners_used) may hold facts about partners_for
  // Per correspondence.
  std::vector<std::uint32_t> pair_src, pair_tgt;
  std::vector<float> pair_d2, scratch;
  // Source neighbourhoods (fixed-capacity cell hash).
  detail::NeighbourhoodIndex index;
  // Geometry of the source points, indexed by point: all of them after prepare_source(), or
  // only the sampled ones when align() computed it (then `prepared` is null).
  std::vector<Eigen::Vector3f> src_normal;
  std::vector<Eigen::Matrix3f> src_cov;
  std::vector<std::uint8_t> src_flags;  // bit 0: normal, bit 1: covariance
  const FeatureCloud* prepared = nullptr;
  std::size_t prepared_size = 0;
  bool needs_source_geometry() const noexcept {
    return config.metric == ErrorMetric::Gicp || config.max_normal_angle_rad < std::numbers::pi;
  }
  // The geometry of the source points marked in `wanted` (nullptr: all of the first n).
  void compute_source_geometry(std::span<const Eigen::Vector3f> pts, const std::uint8_t* wanted) noexcept;
};

namespace {
std::uint8_t flags_of(const detail::Geometry& g) noexcept {
  return static_cast<std::uint8_t>((g.has_normal ? 1 : 0) | (g.has_cov ? 2 : 0));
}
}  // namespace

Icp::Icp(const IcpConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  const std::size_t cap = config.max_source_points;
  m.sample.resize(cap);
  m.partners.resize(cap);
  m.pair_src.resize(cap);
  m.pair_tgt.resize(cap);
  m.pair_d2.resize(cap);
  m.scratch.resize(cap);
  if (m.needs_source_geometry()) {
    m.sampled.resize(cap);
    m.index.reserve(cap);
    m.src_normal.resize(cap);
    m.src_flags.resize(cap);
    if (config.metric == ErrorMetric::Gicp) m.src_cov.resize(cap);
  }
}
Icp::~Icp() = default;
Icp::Icp(Icp&&) noexcept = default;
Icp& Icp::operator=(Icp&&) noexcept = default;
const IcpConfig& Icp::config() const noexcept { return impl_->config; }

void Icp::Impl::compute_source_geometry(std::span<const Eigen::Vector3f> pts, const std::uint8_t* wanted) noexcept {
  const int k = config.normal_method == NormalMethod::Knn ? std::clamp(config.normal_neighbours, 1, 32) : 0;
  index.build(pts.data(), pts.size(), static_cast<float>(config.normal_radius_m), k);
  const detail::GeometryLimits limits = detail::limits_of(config);
  const bool gicp = config.metric == ErrorMetric::Gicp;
  index.for_each_neighbourhood(wanted, [&](std::uint32_t i, const detail::Moments& mo) {
    const detail::Geometry g = detail::analyse(mo, limits);
    src_flags[i] = flags_of(g);
    src_normal[i] = g.normal;
    if (gicp) src_cov[i] = g.cov;
  });
}

void Icp::prepare_source(const FeatureCloud& source) noexcept {
  Impl& m = *impl_;
  m.prepared = nullptr;
  if (!m.needs_source_geometry()) return;  // nothing to reuse
  const std::size_t n = std::min(source.size(), m.src_flags.size());
  m.compute_source_geometry(source.points().subspan(0, n), nullptr);
  m.prepared = &source;
  m.prepared_size = source.size();
}
void Icp::release_source() noexcept { impl_->prepared = nullptr; }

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
  const ErrorMetric metric = c.metric;
  const bool gicp = metric == ErrorMetric::Gicp && t.covs.size() == t.points.size() && !m.src_cov.empty();
  if (metric == ErrorMetric::Gicp && !gicp) return res;  // the target was not built for GICP
  const bool plane = metric == ErrorMetric::PointToPlane;
  const bool normal_filter = c.max_normal_angle_rad < std::numbers::pi && m.index.reserved();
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

  // Source geometry (by point): from prepare_source(), or now for the sampled points only.
  const std::uint8_t* flags = m.src_flags.data();
  const Eigen::Vector3f* src_normals = m.src_normal.data();
  const Eigen::Matrix3f* src_covs = m.src_cov.data();
  if (m.needs_source_geometry() && !(m.prepared == &source && m.prepared_size == source.size())) {
    m.prepared = nullptr;  // the arrays are about to hold this source's sampled points only
    std::fill_n(m.sampled.begin(), n_src, std::uint8_t{0});
    for (std::size_t s = 0; s < ns; ++s) m.sampled[m.sample[s]] = 1;
    m.compute_source_geometry(pts, m.sampled.data());
  }

  const double dmax2 = c.max_correspondence_distance_m * c.max_correspondence_distance_m;
  const float dmax2f = static_cast<float>(std::min(dmax2, 1e30));
  const double noise2 = c.point_noise_m * c.point_noise_m;
  // GICP residual in metres for the kernel and the reported RMS: along the normal the summed
  // covariance is about 2 eps, so sqrt(2 eps e^T W e) is the plane distance.
  const double gicp_scale = 2.0 * detail::kGicpPlaneEpsilon;
  Eigen::Isometry3d T = init;
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  double sum_r2 = 0, sum_wr2 = 0;
  std::size_t kept = 0;
  bool converged = false;
  int it = 0;
  if (m.partners_for != t.build_id) {
    std::fill_n(m.partners.begin(), m.partners_used, Partner{});
    m.partners_for = t.build_id;
    m.partners_used = 0;
  }
  m.partners_used = std::max(m.partners_used, n_src);
  std::size_t last_visited = ns;
  bool coarse = c.coarse_stride > 1 && ns >= c.coarse_min_points;
  for (; it < c.max_iterations; ++it) {
    const Eigen::Matrix3f Rf = T.linear().cast<float>();
    const Eigen::Vector3f tf = T.translation().cast<float>();
    // 1. Correspondences (of every step-th sampled point: see coarse_stride).
    const std::size_t step = coarse ? static_cast<std::size_t>(c.coarse_stride) : 1;
    std::size_t np = 0, visited = 0;
    for (std::size_t s = 0; s < ns; s += step) {
      ++visited;
      const std::uint32_t i = m.sample[s];
      const std::size_t gi = i;
      if (gicp && !(flags[gi] & 2)) continue;
      const std::size_t b = match_bucket(class_aware, cls[i]);
      if (b >= mapping::kPointClassCount || !t.trees[b]) continue;
      const Eigen::Vector3f q = Rf * pts[i] + tf;
      // Reuse the last pair while the query has moved less than half the gap between its two
      // nearest target points at the last search (exact: no other point can have become
      // nearer); otherwise search, bounded by the correspondence distance. A partner left by
      // another source (same target) may lie in another class's bucket: then it is ignored.
      Partner& last = m.partners[i];
      const auto lo = static_cast<std::uint32_t>(t.offset[b]), hi = static_cast<std::uint32_t>(t.offset[b + 1]);
      const auto in_bucket = [&](std::uint32_t j) { return j != kNoPartner && j >= lo && j < hi; };
      if (!in_bucket(last.target)) last.target = last.second = kNoPartner;
      if (last.target == kNoPartner || !((q - last.query).squaredNorm() < last.margin2)) {
        detail::BoundedNearestTwo rs(dmax2f);
        for (const std::uint32_t known : {last.target, last.second})
          if (in_bucket(known)) rs.seed(known - lo, (t.points[known] - q).squaredNorm());
        t.trees[b]->findNeighbors(rs, q.data(), nanoflann::SearchParams());
        last.query = q;
        if (!rs.found()) {
          last.target = last.second = kNoPartner;  // nothing within the bound: search again next time
          continue;
        }
        last.target = lo + rs.best;
        last.second = rs.second == detail::BoundedNearestTwo::kNone ? kNoPartner : lo + rs.second;
        const float margin = 0.5f * (std::sqrt(rs.second2) - std::sqrt(rs.best2));
        last.margin2 = margin * margin;
      }
      // One formula for a found and a kept pair, so that trimming sees the same distance
      // whichever way the pair came (results do not depend on what an Icp searched before).
      const float d2 = (t.points[last.target] - q).squaredNorm();
      if (!(d2 <= dmax2f)) continue;  // a kept pair that drifted past the gate, as a search would
      const std::uint32_t jt = last.target;
      if (normal_filter) {
        if (!(flags[gi] & 1)) continue;
        if (t.normals[jt].squaredNorm() > 0.5f && std::abs((Rf * src_normals[gi]).dot(t.normals[jt])) < cos_max)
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
      const std::uint32_t s = m.pair_src[k];
      const std::uint32_t i = m.sample[s];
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
        Eigen::Matrix3d W;
        double r2;  // squared residual in metres (see gicp_scale)
        if (gicp) {
          // Segal et al. GICP: Sigma = C_q + R C_p R^T, weight Sigma^-1.
          const Eigen::Matrix3d RC = R * src_covs[i].cast<double>();
          Eigen::Matrix3d S = t.covs[j].cast<double>();
          S.noalias() += RC * R.transpose();
          W = detail::symmetric_inverse(S);
          r2 = gicp_scale * e.dot(W * e);
        } else {
          W.setIdentity();
          r2 = e.squaredNorm();
          if (c.mahalanobis) {
            const Eigen::Vector3d rz = R.col(2);
            Eigen::Matrix3d S = 2 * noise2 * Eigen::Matrix3d::Identity() + static_cast<double>(var[i]) * rz * rz.transpose();
            S(2, 2) += static_cast<double>(t.variances[j]);
            W = 2 * noise2 * S.inverse();
          }
        }
        if (c.kernel != RobustKernel::None) W *= kernel_weight(c.kernel, std::sqrt(r2), c.kernel_scale_m);
        // J = [I | A] with A = -[p]x (the left perturbation): H += J^T W J and g += J^T W e by
        // blocks (the lower-left block is filled from the upper-right one after the loop).
        Eigen::Matrix3d A;
        A << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;
        const Eigen::Matrix3d WA = W * A;
        const Eigen::Vector3d We = W * e;
        H.topLeftCorner<3, 3>() += W;
        H.topRightCorner<3, 3>() += WA;
        H.bottomRightCorner<3, 3>().noalias() += A.transpose() * WA;
        g.head<3>() += We;
        g.tail<3>().noalias() += A.transpose() * We;
        sum_r2 += r2;
        sum_wr2 += e.dot(We);
      }
      ++kept;
    }
    if (!plane) H.bottomLeftCorner<3, 3>() = H.topRightCorner<3, 3>().transpose();
    if (kept < c.min_correspondences) {
      res.status = IcpStatus::TooFewCorrespondences;
      res.T_target_source = T;
      res.iterations = it + 1;
      res.correspondences = kept;
      res.inlier_ratio = static_cast<double>(kept) / static_cast<double>(visited);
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
    last_visited = visited;
    if (coarse) {
      if (d.head<3>().norm() < c.coarse_switch_m && d.tail<3>().norm() < c.coarse_switch_rad) coarse = false;
      continue;
    }
    if (d.head<3>().norm() < c.translation_epsilon_m && d.tail<3>().norm() < c.rotation_epsilon_rad) {
      converged = true;
      ++it;
      break;
    }
  }

  res.T_target_source = T;
  res.iterations = it;
  res.correspondences = kept;
  res.inlier_ratio = static_cast<double>(kept) / static_cast<double>(std::max<std::size_t>(last_visited, 1));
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

}  // namespace tnr::loc
