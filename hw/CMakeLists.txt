# hw: pure libraries (no DDS) and, under components/, their framework adapters.
add_subdirectory(sim)
