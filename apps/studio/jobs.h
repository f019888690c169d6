#pragma once
/// Long work of the studio (a solid, a garden) as jobs: each runs on its own thread, reports its
/// progress, can be cancelled (core::Cancelled unwinds it), and keeps its result until fetched
/// or until newer jobs push it out. The HTTP side streams a job's state as server-sent events.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/progress.h"

namespace anthesis::studio {

enum class JobState { Running, Done, Failed, Cancelled };
const char* job_state_name(JobState s);

/// What a job makes: bytes to download and a line that says what they are.
struct JobOutput {
  std::vector<uint8_t> bytes;
  std::string mime = "application/octet-stream";
  std::string filename;
  std::string summary;
};

/// A job's state as the client sees it.
struct JobStatus {
  std::string id, kind;
  JobState state = JobState::Running;
  double progress = 0.0;
  std::string message;  ///< the summary when done, the error when failed
  double seconds = 0.0;
};

class Jobs {
 public:
  using Work = std::function<JobOutput(const core::ProgressFn& progress)>;
  /// At most `running` jobs at once (more are refused: the caller answers 429), `kept`
  /// finished ones remembered.
  explicit Jobs(int running = 2, int kept = 16);
  ~Jobs();  ///< cancels every job and joins its thread
  Jobs(const Jobs&) = delete;
  Jobs& operator=(const Jobs&) = delete;

  /// The new job's id, or "" when `running` jobs are already running.
  std::string start(const std::string& kind, Work work);
  /// False when no job has that id.
  bool status(const std::string& id, JobStatus& out) const;
  bool cancel(const std::string& id);
  /// The output of a finished job (moved out: a second call gets nothing); false otherwise.
  bool take(const std::string& id, JobOutput& out);
  /// Waits until the job's state or progress changes from `seen` (or `timeout` passes).
  void wait_change(const std::string& id, const JobStatus& seen, std::chrono::milliseconds timeout) const;

 private:
  struct Job;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::vector<std::string> order_;  ///< ids, oldest first
  uint64_t next_ = 1;
  int running_limit_, kept_;
  void forget_old();  ///< with mutex_ held
};

}  // namespace anthesis::studio
