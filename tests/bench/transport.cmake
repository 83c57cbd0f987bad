# vantage_bench_transport: one-way latency and throughput, in-process and across processes,
# through vantage and through raw Fast DDS in the same binary.
vantage_benchmark(transport
  SOURCES transport_bench.cpp
  LIBS vantage::runtime fastrtps fastcdr)
