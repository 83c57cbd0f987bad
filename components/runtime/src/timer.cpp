#include <vantage/timer.hpp>

#include <atomic>

namespace vantage {

namespace {
std::atomic<std::uint64_t> g_timer_sequence{0};
}

Timer::Timer(Node& node, Clock& clock, Duration period, std::function<void()> callback)
    : node_(node), clock_(clock), period_(period), callback_(std::move(callback)),
      sequence_(g_timer_sequence.fetch_add(1)) {
  if (clock_.started()) {
    next_ = clock_.now() + period_;
    started_ = true;
  }
}

void Timer::reset() {
  std::lock_guard lock(mutex_);
  canceled_.store(false);
  if (clock_.started()) {
    next_ = clock_.now() + period_;
    started_ = true;
  } else {
    started_ = false;
  }
}

Time Timer::next_deadline() const {
  std::lock_guard lock(mutex_);
  if (!started_) {
    // A simulated clock that had no time yet: the period counts from its first time.
    if (!clock_.started()) return Time(INT64_MAX);
    next_ = clock_.now() + period_;
    started_ = true;
  }
  return next_;
}

bool Timer::is_ready() const {
  if (canceled_.load()) return false;
  return clock_.started() && clock_.now() >= next_deadline();
}

void Timer::fire() {
  {
    std::lock_guard lock(mutex_);
    const Time now = clock_.now();
    next_ += period_;
    if (next_ <= now) next_ = now + period_;  // missed periods are skipped
  }
  callback_();
}

}  // namespace vantage
