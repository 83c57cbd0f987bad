# vantage_bench_slam: the Intel log end to end and the SLAM kernels.
vantage_benchmark(slam SOURCES slam_bench.cpp LIBS vantage::slam)
# vantage_bench_slam_sim: SLAM on the simulated robot driving loops through intel_lab and aces
# (steered by the planner's navigator on the ground-truth map), scored against the ground truth.
if("hw" IN_LIST VANTAGE_MODULES AND "planner" IN_LIST VANTAGE_MODULES)
  vantage_benchmark(slam_sim SOURCES slam_sim.cpp LIBS vantage::slam vantage::sim vantage::planner
    vantage::grid)
endif()
