#pragma once
// Chooses a detector back-end by name: "saliency", "dnn" or "sim".

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/detection.hpp>
#include <vantage/perception/dnn_detector.hpp>
#include <vantage/perception/saliency.hpp>
#include <vantage/perception/sim_detector.hpp>

namespace vantage::perception {

struct DetectorOptions {
  std::string backend = "sim";  ///< saliency | dnn | sim
  SaliencyOptions saliency;
  DnnOptions dnn;
  SimDetectorOptions sim;

  /// The ranges of schema(), then the chosen back-end's own checks (the others' options are
  /// not used, so they need only be in range).
  DetectorResult<void> validate() const;
  /// "backend" (one of detector_backends()) and each back-end's options under its name:
  /// "saliency.*", "dnn.*" (all but mean), "sim.*".
  static const options::Schema<DetectorOptions>& schema();
};

/// The back-end names make_detector accepts.
std::vector<std::string_view> detector_backends();

/// Builds the back-end named by options.backend with its options (validated). Errors:
/// kUnknownBackend (the message lists the known names) or the back-end's own errors.
DetectorResult<std::unique_ptr<Detector>> make_detector(const DetectorOptions& options);

}  // namespace vantage::perception
