#pragma once
// Chooses a detector back-end by name: "saliency", "dnn" or "sim".

#include <memory>
#include <string>
#include <string_view>
#include <vector>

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
};

/// The back-end names make_detector accepts.
std::vector<std::string_view> detector_backends();

/// Builds the back-end named by options.backend with its options (validated). Errors:
/// kUnknownBackend (the message lists the known names) or the back-end's own errors.
DetectorResult<std::unique_ptr<Detector>> make_detector(const DetectorOptions& options);

}  // namespace vantage::perception
