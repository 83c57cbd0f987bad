#pragma once
// Always-on invariant checks of the SLAM library: a violated invariant is a programming error,
// reported with its location before aborting.

#include <cstdio>
#include <cstdlib>

#define VANTAGE_SLAM_CHECK(condition, message)                                                     \
  do {                                                                                             \
    if (!(condition)) {                                                                            \
      std::fprintf(stderr, "%s:%d: invariant violated: %s (%s)\n", __FILE__, __LINE__, #condition, \
                   message);                                                                       \
      std::abort();                                                                                \
    }                                                                                              \
  } while (false)
