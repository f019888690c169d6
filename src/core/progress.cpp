#include "core/progress.h"

#include <algorithm>
#include <mutex>

namespace anthesis::core {

struct Progress::State {
  ProgressFn fn;
  std::mutex mutex;
  double last = 0.0;
  bool cancelled = false;
};

Progress::Progress(ProgressFn fn) {
  if (fn) {
    state_ = std::make_shared<State>();
    state_->fn = std::move(fn);
  }
}

void Progress::report(double fraction) const {
  if (!state_) return;
  const double f = begin_ + (end_ - begin_) * std::clamp(fraction, 0.0, 1.0);
  const std::lock_guard<std::mutex> lock(state_->mutex);
  if (state_->cancelled) throw Cancelled();
  state_->last = std::max(state_->last, f);
  if (!state_->fn(state_->last)) {
    state_->cancelled = true;
    throw Cancelled();
  }
}

Progress Progress::sub(double begin, double end) const {
  Progress p = *this;
  const double b = std::clamp(begin, 0.0, 1.0), e = std::clamp(end, b, 1.0);
  p.begin_ = begin_ + (end_ - begin_) * b;
  p.end_ = begin_ + (end_ - begin_) * e;
  return p;
}

ProgressFn Progress::callback() const {
  if (!state_) return {};
  return [p = *this](double fraction) {
    p.report(fraction);
    return true;
  };
}

void Progress::check() const {
  if (!state_) return;
  const std::lock_guard<std::mutex> lock(state_->mutex);
  if (state_->cancelled) throw Cancelled();
}

}  // namespace anthesis::core
