# vantage_bench_planner: the CSQMI planning step on the fully mapped intel_lab world against the
# seed's per-cell evaluation. Included from tests/bench/CMakeLists.txt.
vantage_benchmark(planner
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planner_bench.cpp
  LIBS vantage::planner vantage::grid
)
