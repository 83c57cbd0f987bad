# planner: pure libraries (no DDS) and, under components/, their framework adapters.
