#pragma once
// Validation shared by World::create and the world loader (which adds file and line).

#include <optional>
#include <string>
#include <utility>

#include <vantage/grid/grid_geometry.hpp>
#include <vantage/sim/error.hpp>
#include <vantage/sim/object.hpp>

namespace vantage::sim::detail {

/// A problem with one object (code and message), or nothing.
std::optional<std::pair<SimError, std::string>> check_object(const SimObject& object,
                                                             const grid::GridGeometry& geometry);

}  // namespace vantage::sim::detail
