#pragma once
// One spdlog logger per node, named after the node, printing like ROS 2:
// "[INFO] [1700000000.123456789] [talker]: message". INFO and below go to stdout, WARN and
// above to stderr. The level comes from VANTAGE_LOG_LEVEL (trace, debug, info, warn, error).

#include <memory>
#include <string>

#include <spdlog/logger.h>

namespace vantage {

std::shared_ptr<spdlog::logger> make_logger(const std::string& name);
/// Sets the level of every logger made so far and of those made later.
void set_log_level(spdlog::level::level_enum level);

}  // namespace vantage
