#include <cmath>
#include <limits>
#include <string>

#include <vantage/base/options.hpp>
#include <vantage/slam/slam_options.hpp>

namespace vantage::slam {
namespace {

// More samples than this per particle make the Gaussian proposal impractically slow.
constexpr double kMaxProposalSamples = 20000;

SlamResult<void> check(bool ok, std::string_view name, double value, std::string_view rule) {
  if (ok) return {};
  return fail(SlamError::kInvalidOptions, "slam option '{}' = {} must be {}", name, value, rule);
}

}  // namespace

std::string_view to_string(SlamError code) {
  switch (code) {
    case SlamError::kInvalidOptions:
      return "invalid options";
    case SlamError::kInvalidScan:
      return "invalid scan";
    case SlamError::kInvalidMap:
      return "invalid map";
    case SlamError::kMapIo:
      return "map i/o";
  }
  return "unknown";
}

const options::Schema<SlamOptions>& SlamOptions::schema() {
  using O = SlamOptions;
  static const options::Schema<O> s = [] {
    constexpr double kBig = 1e6;
    options::Schema<O> s;
    // Filter.
    // Up to 100000 for offline runs (slam-eval --particles); the Slam component allows 10000.
    s.add("particles", &O::particles, {1, 100000}, "", "Number of particles")
        .add("resampleThreshold", &O::resample_threshold, {0.0, 1.0}, "",
             "Resample when Neff < resampleThreshold * particles")
        .add("proposal", &O::proposal,
             {{"gaussian", Proposal::kGaussian}, {"scan_match", Proposal::kScanMatch}},
             "gaussian (the improved proposal of Grisetti et al. 2007) or scan_match (OpenSLAM "
             "GMapping's default path)")
        .add("seed", &O::seed, {0, std::numeric_limits<std::int64_t>::max()}, "",
             "Seed of the filter's random generator (same seed, same input: same map)")
        // Update gates.
        .add("linearUpdate", &O::linear_update, {0.0, kBig}, "m",
             "Process a scan after the robot travelled this far")
        .add("angularUpdate", &O::angular_update, {0.0, kBig}, "rad",
             "Process a scan after the robot turned this much")
        .add("temporalUpdate", &O::temporal_update, {-1.0, kBig}, "s",
             "Process a scan when this many seconds passed since the last (< 0: off)")
        // Map.
        .add("delta", &O::delta, {0.001, 10.0}, "m", "Map resolution (cell edge)")
        .add("xmin", &O::xmin, {-kBig, kBig}, "m", "Initial map extent (it grows)")
        .add("ymin", &O::ymin, {-kBig, kBig}, "m", "Initial map extent (it grows)")
        .add("xmax", &O::xmax, {-kBig, kBig}, "m", "Initial map extent (it grows)")
        .add("ymax", &O::ymax, {-kBig, kBig}, "m", "Initial map extent (it grows)")
        .add("occ_thresh", &O::occ_thresh, {0.0, 1.0}, "",
             "Occupancy above which a published cell is occupied (100)")
        // Scan matcher.
        .add("sigma", &O::sigma, {1e-6, kBig}, "m", "Scan matcher score kernel")
        .add("kernelSize", &O::kernel_size, {0, 5}, "",
             "Search radius in cells for the cell a beam end matches")
        .add("lstep", &O::lstep, {1e-6, kBig}, "m", "Initial translational step")
        .add("astep", &O::astep, {1e-6, kBig}, "rad", "Initial rotational step")
        .add("iterations", &O::iterations, {0, 30}, "", "Step halvings of the matcher")
        .add("lsigma", &O::lsigma, {1e-6, kBig}, "", "Beam likelihood sigma")
        .add("ogain", &O::ogain, {1e-6, kBig}, "", "Gain smoothing the weights")
        .add("lskip", &O::lskip, {0, 1000}, "", "Match every (lskip+1)-th beam (score and likelihood)")
        .add("minimumScore", &O::minimum_score, {0.0, kBig}, "",
             "Below this score the match failed: use odometry")
        // Motion model.
        .add("srr", &O::srr, {0.0, 10.0}, "", "Odometry error in translation from translation")
        .add("srt", &O::srt, {0.0, 10.0}, "", "Odometry error in translation from rotation")
        .add("str", &O::str, {0.0, 10.0}, "", "Odometry error in rotation from translation")
        .add("stt", &O::stt, {0.0, 10.0}, "", "Odometry error in rotation from rotation")
        // Proposal samples.
        .add("llsamplerange", &O::llsamplerange, {0.0, 10.0}, "m",
             "Translational sampling range of the proposal")
        .add("llsamplestep", &O::llsamplestep, {1e-6, 10.0}, "m",
             "Translational sampling step of the proposal")
        .add("lasamplerange", &O::lasamplerange, {0.0, 10.0}, "rad",
             "Angular sampling range of the proposal")
        .add("lasamplestep", &O::lasamplestep, {1e-6, 10.0}, "rad",
             "Angular sampling step of the proposal")
        // Localization.
        .add("initial_xy_std", &O::initial_xy_std, {0.0, 100.0}, "m",
             "Initial particle spread in x and y (localization)")
        .add("initial_yaw_std", &O::initial_yaw_std, {0.0, 10.0}, "rad",
             "Initial particle spread in yaw (localization)");
    return s;
  }();
  return s;
}

SlamResult<void> SlamOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    // "particles: 0 is outside [1, 10000]": the message names the option as the others do.
    const std::size_t colon = e->find(':');
    if (colon == std::string::npos) return fail(SlamError::kInvalidOptions, "slam options: {}", *e);
    return fail(SlamError::kInvalidOptions, "slam option '{}'{}", e->substr(0, colon),
                e->substr(colon));
  }
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const SlamResult<void> checks[] = {
      check(xmin < xmax, "xmin", xmin, "below xmax"),
      check(ymin < ymax, "ymin", ymin, "below ymax"),
      check(!max_range || finite_positive(*max_range), "maxRange", max_range.value_or(0.0),
            "positive"),
      check(!max_urange || finite_positive(*max_urange), "maxUrange", max_urange.value_or(0.0),
            "positive"),
      check(!max_range || !max_urange || *max_urange <= *max_range, "maxUrange",
            max_urange.value_or(0.0), "<= maxRange"),
  };
  for (const auto& c : checks) {
    if (!c) return c;
  }
  const double per_axis_l = 2.0 * std::floor(llsamplerange / llsamplestep + 1e-9) + 1.0;
  const double per_axis_a = 2.0 * std::floor(lasamplerange / lasamplestep + 1e-9) + 1.0;
  const double samples = per_axis_l * per_axis_l * per_axis_a;
  if (samples > kMaxProposalSamples) {
    return fail(SlamError::kInvalidOptions,
                "slam options llsamplerange/llsamplestep/lasamplerange/lasamplestep give {} "
                "proposal samples per particle; at most {} are allowed",
                samples, kMaxProposalSamples);
  }
  return {};
}

ConfigResult<SlamOptions> slam_options_from_yaml(YamlMap& map) {
  SlamOptions o;
  ConfigResult<void> status{};
  const auto read = [&](std::string_view key, auto& field) {
    if (!status) return;
    using T = std::remove_reference_t<decltype(field)>;
    auto v = map.get_or<T>(key, field);
    if (!v) {
      status = std::unexpected(v.error());
      return;
    }
    field = *v;
  };
  const auto read_optional = [&](std::string_view key, std::optional<double>& field) {
    if (!status || !map.has(key)) return;
    auto v = map.get<double>(key);
    if (!v) {
      status = std::unexpected(v.error());
      return;
    }
    field = *v;
  };
  read("particles", o.particles);
  read("resampleThreshold", o.resample_threshold);
  read("linearUpdate", o.linear_update);
  read("angularUpdate", o.angular_update);
  read("temporalUpdate", o.temporal_update);
  read("delta", o.delta);
  read("xmin", o.xmin);
  read("ymin", o.ymin);
  read("xmax", o.xmax);
  read("ymax", o.ymax);
  read("occ_thresh", o.occ_thresh);
  read_optional("maxRange", o.max_range);
  read_optional("maxUrange", o.max_urange);
  read("sigma", o.sigma);
  read("kernelSize", o.kernel_size);
  read("lstep", o.lstep);
  read("astep", o.astep);
  read("iterations", o.iterations);
  read("lsigma", o.lsigma);
  read("ogain", o.ogain);
  read("lskip", o.lskip);
  read("minimumScore", o.minimum_score);
  read("srr", o.srr);
  read("srt", o.srt);
  read("str", o.str);
  read("stt", o.stt);
  read("llsamplerange", o.llsamplerange);
  read("llsamplestep", o.llsamplestep);
  read("lasamplerange", o.lasamplerange);
  read("lasamplestep", o.lasamplestep);
  read("initial_xy_std", o.initial_xy_std);
  read("initial_yaw_std", o.initial_yaw_std);
  std::int64_t seed = static_cast<std::int64_t>(o.seed);
  read("seed", seed);
  std::string proposal = o.proposal == Proposal::kGaussian ? "gaussian" : "scan_match";
  read("proposal", proposal);
  if (!status) return std::unexpected(status.error());
  if (seed < 0) {
    return fail(ConfigError::kOutOfRange, "{}: seed must be >= 0, got {}", map.where("seed"), seed);
  }
  o.seed = static_cast<std::uint64_t>(seed);
  if (proposal == "gaussian") {
    o.proposal = Proposal::kGaussian;
  } else if (proposal == "scan_match") {
    o.proposal = Proposal::kScanMatch;
  } else {
    return fail(ConfigError::kInvalid, "{}: proposal must be 'gaussian' or 'scan_match', got '{}'",
                map.where("proposal"), proposal);
  }
  if (auto done = map.finish(); !done) return std::unexpected(done.error());
  if (auto valid = o.validate(); !valid) {
    return fail(ConfigError::kOutOfRange, "{}: {}", map.file(), valid.error().message);
  }
  return o;
}

}  // namespace vantage::slam
