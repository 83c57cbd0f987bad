#pragma once
// Always-on invariant checks (violations are programming errors, never user errors).

#include <cstdio>
#include <cstdlib>
#include <source_location>

namespace vantage::planner::detail {

inline void check(bool condition, const char* what,
                  std::source_location where = std::source_location::current()) {
  if (condition) return;
  std::fprintf(stderr, "%s:%u: invariant violated: %s\n", where.file_name(),
               static_cast<unsigned>(where.line()), what);
  std::abort();
}

}  // namespace vantage::planner::detail
