#pragma once
// What a subscription knows about a received message besides its content.

#include <vantage/base/time.hpp>

namespace vantage {

struct MessageInfo {
  Time source_timestamp;    ///< when the publisher wrote it (system time)
  Time received_timestamp;  ///< when it reached this process (system time)
  bool from_intra_process = false;
};

}  // namespace vantage
