#include <fmt/format.h>

#include <vantage/base/options.hpp>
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

const options::Schema<DetectorOptions>& DetectorOptions::schema() {
  using O = DetectorOptions;
  static const options::Schema<O> s = [] {
    std::vector<std::string> backends;
    for (const std::string_view b : detector_backends()) backends.emplace_back(b);
    // The whole set is checked by validate(), which checks only the chosen back-end as a whole
    // (a dnn without a model is fine with sim): the back-ends' schemas come without their checks.
    const auto ranges_only = [](auto schema) { return schema.check_with({}); };
    options::Schema<O> o;
    o.add("backend", &O::backend, "Detector back-end: saliency | dnn | sim", backends)
        .nest("saliency", &O::saliency, ranges_only(SaliencyOptions::schema()))
        .nest("dnn", &O::dnn, ranges_only(DnnOptions::schema()))
        .nest("sim", &O::sim, ranges_only(SimDetectorOptions::schema()));
    return o;
  }();
  return s;
}

DetectorResult<void> DetectorOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(DetectorError::kInvalidOptions, "{}", *e);
  if (backend == "saliency") return saliency.validate();
  if (backend == "dnn") return dnn.validate();
  return sim.validate();
}

DetectorResult<std::unique_ptr<Detector>> make_detector(const DetectorOptions& options) {
  if (options.backend == "saliency") return boxed(SaliencyDetector::create(options.saliency));
  if (options.backend == "dnn") return boxed(DnnDetector::create(options.dnn));
  if (options.backend == "sim") return boxed(SimDetector::create(options.sim));
  return fail(DetectorError::kUnknownBackend, "unknown detector '{}' (known: {})", options.backend,
              fmt::join(detector_backends(), ", "));
}

}  // namespace vantage::perception
