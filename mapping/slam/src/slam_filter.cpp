#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include <vantage/slam/resampling.hpp>
#include <vantage/slam/slam_filter.hpp>

#include "check.hpp"

namespace vantage::slam {
namespace {

MatcherOptions matcher_options(const SlamOptions& o, double resolution) {
  MatcherOptions m;
  m.resolution = resolution;
  m.sigma = o.sigma;
  m.kernel_size = o.kernel_size;
  m.lstep = o.lstep;
  m.astep = o.astep;
  m.iterations = o.iterations;
  m.lsigma = o.lsigma;
  return m;
}

SlamResult<void> check_scan(const PlanarScan& scan) {
  if (scan.ranges.empty()) return fail(SlamError::kInvalidScan, "scan has no beams");
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment)) {
    return fail(SlamError::kInvalidScan, "scan angles are not finite (angle_min {}, increment {})",
                scan.angle_min, scan.angle_increment);
  }
  if (!(scan.range_max > scan.range_min) || !(scan.range_min >= 0.0)) {
    return fail(SlamError::kInvalidScan, "scan range limits [{}, {}] are not a valid interval",
                scan.range_min, scan.range_max);
  }
  return {};
}

// Half-width (in steps) of the proposal's sample grid on one axis.
int sample_half_width(double range, double step) {
  return static_cast<int>(std::floor(range / step + 1e-9));
}

}  // namespace

SlamFilter::SlamFilter(const SlamOptions& options, TileMap map, bool map_fixed)
    : options_(options),
      matcher_(matcher_options(options, map.resolution())),
      motion_(MotionNoise{options.srr, options.srt, options.str, options.stt}),
      rng_(options.seed),
      map_fixed_(map_fixed) {
  const auto n = static_cast<std::size_t>(options.particles);
  particles_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) particles_.push_back(Particle{Pose2{}, map, 0.0, 0.0, {}});
  weights_.assign(n, 1.0 / static_cast<double>(n));
}

SlamFilter::~SlamFilter() {
  for (Particle& p : particles_) release_chain(std::move(p.node));
}

SlamResult<SlamFilter> SlamFilter::create(const SlamOptions& options) {
  if (auto valid = options.validate(); !valid) return std::unexpected(valid.error());
  TileMap map(options.delta, {options.xmin, options.ymin}, {options.xmax, options.ymax});
  return SlamFilter(options, std::move(map), false);
}

SlamResult<SlamFilter> SlamFilter::create_localization(const SlamOptions& options,
                                                       const grid::OccupancyGrid& map,
                                                       const Pose2& initial_pose) {
  if (auto valid = options.validate(); !valid) return std::unexpected(valid.error());
  const grid::GridGeometry& g = map.geometry;
  if (g.width <= 0 || g.height <= 0 || map.cells.size() != g.cell_count()) {
    return fail(SlamError::kInvalidMap,
                "localization map is empty or inconsistent ({} x {}, {} cells)", g.width, g.height,
                map.cells.size());
  }
  if (!(g.resolution > 0.0) || !std::isfinite(g.resolution)) {
    return fail(SlamError::kInvalidMap, "localization map resolution {} is not positive",
                g.resolution);
  }
  SlamFilter filter(options, tile_map_from_occupancy_grid(map), true);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Particle& p : filter.particles_) {
    p.pose = {initial_pose.x + options.initial_xy_std * normal(filter.rng_),
              initial_pose.y + options.initial_xy_std * normal(filter.rng_),
              normalize_angle(initial_pose.yaw + options.initial_yaw_std * normal(filter.rng_))};
  }
  return filter;
}

PrepareOptions SlamFilter::prepare_options(const PlanarScan& scan) const {
  PrepareOptions p;
  p.max_range = options_.max_range.value_or(scan.range_max - 0.01);
  p.max_urange = std::min(options_.max_urange.value_or(p.max_range), p.max_range);
  p.lskip = options_.lskip;
  return p;
}

SlamResult<StepResult> SlamFilter::process(const Pose2& odom, const PlanarScan& scan,
                                           const Pose2& laser_mount) {
  if (auto ok = check_scan(scan); !ok) return std::unexpected(ok.error());
  const std::size_t index = inputs_++;
  StepResult result;

  if (!started_) {
    started_ = true;
    last_odom_ = odom;
    last_processed_odom_ = odom;
    last_processed_stamp_ = scan.stamp;
    if (!map_fixed_) {
      // The map frame starts at the odometry frame; one map shared by all particles.
      const PreparedScan prepared = prepare_scan(scan, laser_mount, prepare_options(scan));
      integrate_scan(particles_.front().map, prepared, odom);
      for (Particle& p : particles_) {
        p.pose = odom;
        p.map = particles_.front().map;
      }
      auto root = std::make_shared<Node>(Node{{scan.stamp, index, odom, odom}, nullptr});
      for (Particle& p : particles_) p.node = root;
      ++processed_;
      result.processed = true;
      result.neff = static_cast<double>(particles_.size());
      result.pose = odom;
      result.map_to_odom = best_pose() * odom.inverse();
      return result;
    }
  } else {
    const Pose2 step = relative(last_odom_, odom);
    linear_travel_ += std::hypot(step.x, step.y);
    angular_travel_ += std::abs(step.yaw);
    last_odom_ = odom;
    const bool gate = linear_travel_ >= options_.linear_update ||
                      angular_travel_ >= options_.angular_update ||
                      (options_.temporal_update >= 0.0 &&
                       to_seconds(scan.stamp - last_processed_stamp_) > options_.temporal_update);
    if (!gate) {
      result.pose = best_pose() * relative(last_processed_odom_, odom);
      result.map_to_odom = map_to_odom();
      result.neff = effective_sample_size(weights_);
      return result;
    }
  }

  const Pose2 delta = relative(last_processed_odom_, odom);
  const PreparedScan prepared = prepare_scan(scan, laser_mount, prepare_options(scan));
  for (Particle& p : particles_) {
    if (!propose(p, delta, prepared, result.evaluations)) ++result.failed_matches;
  }
  update_weights_and_resample(prepared, result);
  append_nodes({scan.stamp, index, Pose2{}, odom});
  last_processed_odom_ = odom;
  last_processed_stamp_ = scan.stamp;
  linear_travel_ = 0.0;
  angular_travel_ = 0.0;
  ++processed_;
  result.processed = true;
  result.pose = best_pose();
  result.map_to_odom = map_to_odom();
  return result;
}

bool SlamFilter::propose(Particle& p, const Pose2& delta, const PreparedScan& full_scan,
                         long& evaluations) {
  if (options_.proposal == Proposal::kScanMatch) {
    const PreparedScan& scan = full_scan;
    const Pose2 start = motion_.sample(p.pose, delta, rng_);
    const ScanMatcher::Match m = matcher_.optimize(p.map, scan, start);
    evaluations += m.evaluations + 1;
    const bool ok = m.score > options_.minimum_score;
    p.pose = ok ? m.pose : start;
    const double l = matcher_.log_likelihood(p.map, scan, p.pose);
    p.log_weight += l;
    p.log_weight_sum += l;
    return ok;
  }

  const PreparedScan& scan = full_scan;
  const Pose2 start = motion_.sample(p.pose, delta, rng_);
  ScanMatcher::Match m = matcher_.optimize(p.map, scan, start);
  evaluations += m.evaluations;
  if (m.score > options_.minimum_score && !map_fixed_) {
    // Refined on the beams that end in observed space: beams onto surface seen for the first
    // time would otherwise pull the match towards poses that slide it onto mapped surface.
    const PreparedScan seen = observed_part(p.map, full_scan, m.pose);
    if (!seen.match.empty()) {
      const ScanMatcher::Match refined = matcher_.optimize(p.map, seen, m.pose);
      evaluations += refined.evaluations;
      m.pose = refined.pose;
    }
  }
  if (!(m.score > options_.minimum_score)) {
    ++evaluations;
    p.pose = start;
    const double l = matcher_.log_likelihood(p.map, scan, p.pose);
    p.log_weight += l;
    p.log_weight_sum += l;
    return false;
  }

  // Poses on a grid around the match, weighted by likelihood x motion model (Grisetti et al.
  // 2007, eq. 19-20); offsets are relative to the match. The likelihood counts only the beams
  // that end, at the match, in space this particle's map has observed: beams onto surface seen
  // for the first time would otherwise favour the samples that slide it onto mapped surface.
  // (A fixed map does not grow from the matches: there the bias would not accumulate.)
  const PreparedScan seen = map_fixed_ ? PreparedScan{} : observed_part(p.map, full_scan, m.pose);
  const PreparedScan& evidence = seen.match.empty() ? full_scan : seen;
  const int nl = sample_half_width(options_.llsamplerange, options_.llsamplestep);
  const int na = sample_half_width(options_.lasamplerange, options_.lasamplestep);
  struct Sample {
    Eigen::Vector3d offset;
    double log_weight;
  };
  const long count = static_cast<long>(2 * nl + 1) * (2 * nl + 1) * (2 * na + 1);
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(count));
  evaluations += count;
  double lmax = -std::numeric_limits<double>::infinity();
  for (int ix = -nl; ix <= nl; ++ix) {
    for (int iy = -nl; iy <= nl; ++iy) {
      for (int it = -na; it <= na; ++it) {
        const Eigen::Vector3d offset(ix * options_.llsamplestep, iy * options_.llsamplestep,
                                     it * options_.lasamplestep);
        const Pose2 x{m.pose.x + offset.x(), m.pose.y + offset.y(),
                      normalize_angle(m.pose.yaw + offset.z())};
        const double lw =
            matcher_.log_likelihood(p.map, evidence, x) + motion_.log_density(p.pose, delta, x);
        samples.push_back({offset, lw});
        lmax = std::max(lmax, lw);
      }
    }
  }
  double eta = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Sample& s : samples) {
    const double w = std::exp(s.log_weight - lmax);
    eta += w;
    mean += w * s.offset;
  }
  mean /= eta;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Sample& s : samples) {
    const double w = std::exp(s.log_weight - lmax);
    const Eigen::Vector3d d = s.offset - mean;
    cov += w * d * d.transpose();
  }
  cov /= eta;
  // A floor of a quarter sample step keeps the proposal a proper Gaussian when the likelihood
  // concentrates on one sample.
  const double fl = 0.25 * options_.llsamplestep;
  const double fa = 0.25 * options_.lasamplestep;
  cov += Eigen::Vector3d(fl * fl, fl * fl, fa * fa).asDiagonal();

  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d z(normal(rng_), normal(rng_), normal(rng_));
  const Eigen::LLT<Eigen::Matrix3d> llt(cov);
  const Eigen::Vector3d draw =
      mean + (llt.info() == Eigen::Success
                  ? Eigen::Vector3d(llt.matrixL() * z)
                  : Eigen::Vector3d(cov.diagonal().cwiseSqrt().cwiseProduct(z)));
  p.pose = {m.pose.x + draw.x(), m.pose.y + draw.y(), normalize_angle(m.pose.yaw + draw.z())};
  const double log_eta = lmax + std::log(eta);
  p.log_weight += log_eta;
  p.log_weight_sum += log_eta;
  return true;
}

void SlamFilter::update_weights_and_resample(const PreparedScan& scan, StepResult& result) {
  const std::size_t n = particles_.size();
  std::vector<double> log_weights(n);
  for (std::size_t i = 0; i < n; ++i) log_weights[i] = particles_[i].log_weight;
  weights_ = normalized_weights(log_weights, 1.0 / (options_.ogain * static_cast<double>(n)));
  result.neff = effective_sample_size(weights_);

  if (result.neff < options_.resample_threshold * static_cast<double>(n)) {
    const std::vector<std::size_t> picks = systematic_resample(weights_, n, rng_);
    std::vector<Particle> next;
    next.reserve(n);
    std::size_t previous = std::numeric_limits<std::size_t>::max();
    for (std::size_t pick : picks) {
      // Copies of one particle share its pose: integrate once, then share the map.
      if (pick != previous && !map_fixed_) {
        integrate_scan(particles_[pick].map, scan, particles_[pick].pose);
      }
      previous = pick;
      next.push_back(particles_[pick]);
      next.back().log_weight = 0.0;
    }
    for (Particle& p : particles_) release_chain(std::move(p.node));
    particles_ = std::move(next);
    weights_.assign(n, 1.0 / static_cast<double>(n));
    result.resampled = true;
    ++resamplings_;
  } else if (!map_fixed_) {
    for (Particle& p : particles_) integrate_scan(p.map, scan, p.pose);
  }
}

void SlamFilter::append_nodes(const TrajectoryPoint& point) {
  for (Particle& p : particles_) {
    TrajectoryPoint here = point;
    here.pose = p.pose;
    p.node = std::make_shared<Node>(Node{here, std::move(p.node)});
  }
}

void SlamFilter::release_chain(std::shared_ptr<Node> node) {
  // Frees a chain iteratively; destroying it recursively could exhaust the stack on long runs.
  while (node && node.use_count() == 1) {
    std::shared_ptr<Node> parent = std::move(node->parent);
    node.reset();
    node = std::move(parent);
  }
}

std::size_t SlamFilter::best_index() const {
  std::size_t best = 0;
  for (std::size_t i = 1; i < particles_.size(); ++i) {
    if (particles_[i].log_weight_sum > particles_[best].log_weight_sum) best = i;
  }
  return best;
}

Pose2 SlamFilter::best_pose() const {
  return particles_[best_index()].pose;
}

Pose2 SlamFilter::map_to_odom() const {
  return best_pose() * last_processed_odom_.inverse();
}

grid::OccupancyGrid SlamFilter::occupancy_grid() const {
  return best_map().to_occupancy_grid(options_.occ_thresh);
}

const TileMap& SlamFilter::best_map() const {
  return particles_[best_index()].map;
}

std::vector<TrajectoryPoint> SlamFilter::trajectory() const {
  std::vector<TrajectoryPoint> out;
  for (const Node* n = particles_[best_index()].node.get(); n; n = n->parent.get()) {
    out.push_back(n->point);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

ParticleView SlamFilter::particle(std::size_t i) const {
  VANTAGE_SLAM_CHECK(i < particles_.size(), "particle index out of range");
  const Particle& p = particles_[i];
  return {p.pose, weights_[i], p.log_weight, &p.map};
}

std::size_t SlamFilter::map_storage_bytes() const {
  std::vector<const TileMap*> maps;
  maps.reserve(particles_.size());
  for (const Particle& p : particles_) maps.push_back(&p.map);
  return TileMap::shared_storage_bytes(maps);
}

}  // namespace vantage::slam
