#include <cmath>
#include <string>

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

SlamResult<void> SlamOptions::validate() const {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const SlamResult<void> checks[] = {
      check(particles >= 1 && particles <= 100000, "particles", particles, "in [1, 100000]"),
      check(resample_threshold >= 0.0 && resample_threshold <= 1.0, "resampleThreshold",
            resample_threshold, "in [0, 1]"),
      check(finite_non_negative(linear_update), "linearUpdate", linear_update, ">= 0"),
      check(finite_non_negative(angular_update), "angularUpdate", angular_update, ">= 0"),
      check(std::isfinite(temporal_update), "temporalUpdate", temporal_update,
            "finite (negative disables it)"),
      check(finite_positive(delta) && delta <= 10.0, "delta", delta, "in (0, 10]"),
      check(std::isfinite(xmin) && std::isfinite(xmax) && xmin < xmax, "xmin", xmin,
            "finite and below xmax"),
      check(std::isfinite(ymin) && std::isfinite(ymax) && ymin < ymax, "ymin", ymin,
            "finite and below ymax"),
      check(occ_thresh >= 0.0 && occ_thresh <= 1.0, "occ_thresh", occ_thresh, "in [0, 1]"),
      check(!max_range || finite_positive(*max_range), "maxRange", max_range.value_or(0.0),
            "positive"),
      check(!max_urange || finite_positive(*max_urange), "maxUrange", max_urange.value_or(0.0),
            "positive"),
      check(!max_range || !max_urange || *max_urange <= *max_range, "maxUrange",
            max_urange.value_or(0.0), "<= maxRange"),
      check(finite_positive(sigma), "sigma", sigma, "positive"),
      check(kernel_size >= 0 && kernel_size <= 5, "kernelSize", kernel_size, "in [0, 5]"),
      check(finite_positive(lstep), "lstep", lstep, "positive"),
      check(finite_positive(astep), "astep", astep, "positive"),
      check(iterations >= 0 && iterations <= 30, "iterations", iterations, "in [0, 30]"),
      check(finite_positive(lsigma), "lsigma", lsigma, "positive"),
      check(finite_positive(ogain), "ogain", ogain, "positive"),
      check(lskip >= 0 && lskip <= 1000, "lskip", lskip, "in [0, 1000]"),
      check(std::isfinite(minimum_score), "minimumScore", minimum_score, "finite"),
      check(finite_non_negative(srr), "srr", srr, ">= 0"),
      check(finite_non_negative(srt), "srt", srt, ">= 0"),
      check(finite_non_negative(str), "str", str, ">= 0"),
      check(finite_non_negative(stt), "stt", stt, ">= 0"),
      check(finite_non_negative(llsamplerange), "llsamplerange", llsamplerange, ">= 0"),
      check(finite_positive(llsamplestep), "llsamplestep", llsamplestep, "positive"),
      check(finite_non_negative(lasamplerange), "lasamplerange", lasamplerange, ">= 0"),
      check(finite_positive(lasamplestep), "lasamplestep", lasamplestep, "positive"),
      check(finite_non_negative(initial_xy_std), "initial_xy_std", initial_xy_std, ">= 0"),
      check(finite_non_negative(initial_yaw_std), "initial_yaw_std", initial_yaw_std, ">= 0"),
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
