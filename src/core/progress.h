#pragma once
/// Progress and cancellation for long work: a callback told the fraction done, which may ask
/// the work to stop. The CLI draws it as a progress bar on a terminal, the studio streams it.
#include <functional>
#include <memory>
#include <stdexcept>

namespace anthesis::core {

/// Called with the fraction done, in [0, 1] and never decreasing; returns false to cancel.
using ProgressFn = std::function<bool(double fraction)>;

/// Thrown by Progress::report when the callback asked to stop; the work unwinds and writes
/// nothing (outputs go to temporary files that are renamed only on success).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// A job's share of the progress bar: its fractions in [0, 1] map onto [begin, end] of the
/// callback's range, so stages nest (`sub`). Reports from several threads are serialised, and
/// a report below one already made is raised to it. An empty callback costs one branch.
class Progress {
 public:
  Progress() = default;
  explicit Progress(ProgressFn fn);

  /// This job is `fraction` done; throws Cancelled when the callback returns false.
  void report(double fraction) const;
  /// The part of this job that runs from `begin` to `end` of it (both in [0, 1]).
  Progress sub(double begin, double end) const;
  /// Throws Cancelled when cancel was asked before (without calling the callback again).
  void check() const;
  bool active() const { return static_cast<bool>(state_); }
  /// A callback that reports into this job's share (for work that takes a ProgressFn); empty
  /// when this progress has no callback. It throws Cancelled rather than returning false.
  ProgressFn callback() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
  double begin_ = 0.0, end_ = 1.0;
};

}  // namespace anthesis::core
