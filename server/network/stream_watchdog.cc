#include "server/network/stream_watchdog.h"

#include <vector>

#include "absl/time/clock.h"

namespace rbplan::server {

StreamWatchdog::StreamWatchdog(absl::Duration tick, const Clock* clock)
    : tick_(tick), clock_(clock) {
  thread_ = std::thread([this] { Loop(); });
}

StreamWatchdog::~StreamWatchdog() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void StreamWatchdog::Arm(WatchedStream* stream, WatchedStream::Wait wait, absl::Time deadline) {
  bool now;
  {
    std::lock_guard lock(mutex_);
    now = draining_ && wait == WatchedStream::Wait::kRead;
    armed_[stream] = Entry{wait, now ? absl::InfinitePast() : deadline};
  }
  if (now) changed_.notify_all();
}

void StreamWatchdog::Disarm(WatchedStream* stream) {
  std::unique_lock lock(mutex_);
  armed_.erase(stream);
  // A stream disarming itself from inside its own expiry must not wait for
  // itself.
  if (std::this_thread::get_id() == thread_.get_id()) return;
  changed_.wait(lock, [&] { return firing_ != stream; });
}

int StreamWatchdog::ExpireAllReads() {
  std::unique_lock lock(mutex_);
  int expired = 0;
  for (auto& [stream, entry] : armed_) {
    if (entry.wait == WatchedStream::Wait::kRead) {
      entry.deadline = absl::InfinitePast();
      ++expired;
    }
  }
  lock.unlock();
  changed_.notify_all();
  return expired;
}

void StreamWatchdog::BeginDrain() {
  {
    std::lock_guard lock(mutex_);
    draining_ = true;
  }
  ExpireAllReads();
}

bool StreamWatchdog::draining() const {
  std::lock_guard lock(mutex_);
  return draining_;
}

int StreamWatchdog::armed() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(armed_.size());
}

void StreamWatchdog::Fire(std::unique_lock<std::mutex>& lock, WatchedStream* stream,
                          WatchedStream::Wait wait) {
  firing_ = stream;
  lock.unlock();
  stream->OnWatchdogExpired(wait);
  lock.lock();
  firing_ = nullptr;
  changed_.notify_all();
}

void StreamWatchdog::Loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    const absl::Time now = clock_->Now();
    std::vector<WatchedStream*> due;
    for (const auto& [stream, entry] : armed_) {
      if (entry.deadline <= now) due.push_back(stream);
    }
    for (WatchedStream* stream : due) {
      // The lock was released while the previous one fired: a stream
      // disarmed since (and perhaps gone) or re-armed for later is skipped.
      const auto it = armed_.find(stream);
      if (it == armed_.end() || it->second.deadline > now) continue;
      const WatchedStream::Wait wait = it->second.wait;
      armed_.erase(it);
      Fire(lock, stream, wait);
    }
    changed_.wait_for(lock, absl::ToChronoNanoseconds(tick_), [&] {
      if (stopping_) return true;
      for (const auto& [stream, entry] : armed_) {
        if (entry.deadline == absl::InfinitePast()) return true;
      }
      return false;
    });
  }
}

}  // namespace rbplan::server
