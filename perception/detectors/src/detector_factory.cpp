#include <fmt/format.h>

#include <vantage/perception/detector_factory.hpp>

namespace vantage::perception {
namespace {

template <typename T>
DetectorResult<std::unique_ptr<Detector>> boxed(DetectorResult<T>&& made) {
  if (!made) return std::unexpected(std::move(made.error()));
  return std::make_unique<T>(std::move(*made));
}

}  // namespace

std::vector<std::string_view> detector_backends() {
  return {"saliency", "dnn", "sim"};
}

DetectorResult<std::unique_ptr<Detector>> make_detector(const DetectorOptions& options) {
  if (options.backend == "saliency") return boxed(SaliencyDetector::create(options.saliency));
  if (options.backend == "dnn") return boxed(DnnDetector::create(options.dnn));
  if (options.backend == "sim") return boxed(SimDetector::create(options.sim));
  return fail(DetectorError::kUnknownBackend, "unknown detector '{}' (known: {})", options.backend,
              fmt::join(detector_backends(), ", "));
}

}  // namespace vantage::perception
