#pragma once
// Errors of the planner libraries: a person must act on them (bad options, inputs that do not
// fit together, a planner name nobody registered).

#include <string_view>

#include <vantage/base/result.hpp>

namespace vantage::planner {

enum class PlannerError {
  kInvalidOptions,  ///< an option is out of range or inconsistent with another
  kInvalidInput,    ///< inputs do not fit together (grid sizes, a missing angle grid)
  kUnknownPlanner,  ///< no goal selector is registered under the requested name
};

std::string_view to_string(PlannerError code);

template <typename T>
using PlannerResult = Result<T, PlannerError>;

}  // namespace vantage::planner
