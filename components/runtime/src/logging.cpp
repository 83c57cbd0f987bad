#include <vantage/logging.hpp>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/base_sink.h>

namespace vantage {

namespace {

// INFO and below to stdout, WARN and above to stderr, like ROS 2 console output.
class ConsoleSink : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t formatted;
    formatter_->format(msg, formatted);
    std::FILE* out = msg.level >= spdlog::level::warn ? stderr : stdout;
    std::fwrite(formatted.data(), 1, formatted.size(), out);
    std::fflush(out);
  }
  void flush_() override {
    std::fflush(stdout);
    std::fflush(stderr);
  }
};

class UpperLevel : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    static constexpr const char* kNames[] = {"DEBUG", "DEBUG", "INFO", "WARN", "ERROR", "FATAL", ""};
    const char* name = kNames[static_cast<int>(msg.level)];
    dest.append(name, name + std::strlen(name));
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<UpperLevel>();
  }
};

struct Registry {
  std::mutex mutex;
  std::shared_ptr<spdlog::sinks::sink> sink;
  std::vector<std::weak_ptr<spdlog::logger>> loggers;
  spdlog::level::level_enum level = spdlog::level::info;

  Registry() {
    auto console = std::make_shared<ConsoleSink>();
    auto formatter = std::make_unique<spdlog::pattern_formatter>();
    formatter->add_flag<UpperLevel>('*');
    formatter->set_pattern("[%*] [%E.%F] [%n]: %v");
    console->set_formatter(std::move(formatter));
    sink = console;
    if (const char* env = std::getenv("VANTAGE_LOG_LEVEL")) {
      level = spdlog::level::from_str(env);
    }
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

std::shared_ptr<spdlog::logger> make_logger(const std::string& name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto logger = std::make_shared<spdlog::logger>(name, r.sink);
  logger->set_level(r.level);
  logger->flush_on(spdlog::level::warn);
  r.loggers.push_back(logger);
  return logger;
}

void set_log_level(spdlog::level::level_enum level) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.level = level;
  std::erase_if(r.loggers, [](const auto& w) { return w.expired(); });
  for (const auto& w : r.loggers) {
    if (auto l = w.lock()) l->set_level(level);
  }
}

}  // namespace vantage
