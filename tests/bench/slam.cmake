# vantage_bench_slam: the Intel log end to end and the SLAM kernels. Linked --as-needed so that
# the measured process, like a SLAM process, does not load OpenCV's image codecs.
vantage_benchmark(slam SOURCES slam_bench.cpp LIBS vantage::slam)
target_link_options(vantage_bench_slam PRIVATE -Wl,--as-needed)
