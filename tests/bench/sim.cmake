# vantage_bench_sim: the simulated robot (10-minute mission, per-sample costs).
vantage_benchmark(sim
  SOURCES sim_bench.cpp
  LIBS vantage::sim)
