#include <vantage/clock.hpp>

#include <algorithm>

namespace vantage {

Time Clock::now() const {
  switch (type_) {
    case ClockType::kSystem:
      return Time(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count());
    case ClockType::kSteady:
      return Time(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count());
    case ClockType::kSimulated: return Time(sim_ns_.load(std::memory_order_acquire));
  }
  return Time();
}

void Clock::set_time(Time t) {
  if (type_ != ClockType::kSimulated) return;
  sim_ns_.store(t.nanoseconds(), std::memory_order_release);
  started_.store(true, std::memory_order_release);
  std::lock_guard lock(listeners_mutex_);
  for (WakeSignal* s : listeners_) s->notify();
}

bool Clock::started() const {
  return type_ != ClockType::kSimulated || started_.load(std::memory_order_acquire);
}

void Clock::add_listener(WakeSignal* signal) {
  std::lock_guard lock(listeners_mutex_);
  listeners_.push_back(signal);
}

void Clock::remove_listener(WakeSignal* signal) {
  std::lock_guard lock(listeners_mutex_);
  auto it = std::find(listeners_.begin(), listeners_.end(), signal);
  if (it != listeners_.end()) listeners_.erase(it);
}

void WakeSignal::notify() {
  {
    std::lock_guard lock(mutex_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
  }
  cv_.notify_all();
}

std::uint64_t WakeSignal::wait(std::uint64_t seen, Duration timeout) {
  std::unique_lock lock(mutex_);
  auto changed = [&] { return generation_.load(std::memory_order_acquire) != seen; };
  if (timeout.count() < 0) {
    cv_.wait(lock, changed);
  } else {
    cv_.wait_for(lock, timeout, changed);
  }
  return generation_.load(std::memory_order_acquire);
}

}  // namespace vantage
