#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

std::string_view to_string(PlannerError code) {
  switch (code) {
    case PlannerError::kInvalidOptions:
      return "invalid options";
    case PlannerError::kInvalidInput:
      return "invalid input";
    case PlannerError::kUnknownPlanner:
      return "unknown planner";
  }
  return "unknown error";
}

}  // namespace vantage::planner
