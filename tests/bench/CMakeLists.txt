# Benchmarks: one program per subsystem, build/bin/vantage_bench_<name>; figures in BENCHMARKS.md.
