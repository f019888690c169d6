#include "jobs.h"

#include <algorithm>
#include <atomic>
#include <exception>

#include "core/error.h"

namespace anthesis::studio {

const char* job_state_name(JobState s) {
  switch (s) {
    case JobState::Running: return "running";
    case JobState::Done: return "done";
    case JobState::Failed: return "failed";
    case JobState::Cancelled: return "cancelled";
  }
  return "?";
}

struct Jobs::Job {
  JobStatus status;
  JobOutput output;
  bool taken = false;
  std::atomic<bool> cancel{false};
  std::thread worker;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

Jobs::Jobs(int running, int kept) : running_limit_(running), kept_(kept) {}

Jobs::~Jobs() {
  std::vector<std::shared_ptr<Job>> all;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, j] : jobs_) {
      j->cancel = true;
      all.push_back(j);
    }
  }
  for (auto& j : all)
    if (j->worker.joinable()) j->worker.join();
}

void Jobs::forget_old() {
  // Finished jobs beyond `kept_`, oldest first; their threads have ended.
  int finished = 0;
  for (const std::string& id : order_) finished += jobs_.at(id)->status.state != JobState::Running;
  for (auto it = order_.begin(); it != order_.end() && finished > kept_;) {
    const std::shared_ptr<Job> j = jobs_.at(*it);
    if (j->status.state == JobState::Running) {
      ++it;
      continue;
    }
    if (j->worker.joinable()) j->worker.join();
    jobs_.erase(*it);
    it = order_.erase(it);
    --finished;
  }
}

std::string Jobs::start(const std::string& kind, Work work) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int running = static_cast<int>(std::count_if(jobs_.begin(), jobs_.end(), [](const auto& kv) {
    return kv.second->status.state == JobState::Running;
  }));
  if (running >= running_limit_) return "";
  forget_old();
  auto job = std::make_shared<Job>();
  job->status.id = std::to_string(next_++);
  job->status.kind = kind;
  jobs_[job->status.id] = job;
  order_.push_back(job->status.id);
  job->worker = std::thread([this, job, work = std::move(work)] {
    const core::ProgressFn progress = [this, job](double f) {
      {
        std::lock_guard<std::mutex> l(mutex_);
        job->status.progress = std::max(job->status.progress, std::clamp(f, 0.0, 1.0));
      }
      changed_.notify_all();
      return !job->cancel.load();
    };
    JobOutput out;
    JobState state = JobState::Done;
    std::string message;
    try {
      out = work(progress);
      message = out.summary;
      if (job->cancel) state = JobState::Cancelled, message = "cancelled";
    } catch (const core::Cancelled&) {
      state = JobState::Cancelled;
      message = "cancelled";
    } catch (const std::exception& e) {
      state = JobState::Failed;
      message = e.what();
    }
    {
      std::lock_guard<std::mutex> l(mutex_);
      job->status.state = state;
      job->status.message = message;
      if (state == JobState::Done) job->status.progress = 1.0, job->output = std::move(out);
      job->status.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - job->started).count();
    }
    changed_.notify_all();
  });
  return job->status.id;
}

bool Jobs::status(const std::string& id, JobStatus& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  out = it->second->status;
  if (out.state == JobState::Running)
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second->started).count();
  return true;
}

bool Jobs::cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  it->second->cancel = true;
  return true;
}

bool Jobs::take(const std::string& id, JobOutput& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second->status.state != JobState::Done || it->second->taken) return false;
  out = std::move(it->second->output);
  it->second->taken = true;
  return true;
}

void Jobs::wait_change(const std::string& id, const JobStatus& seen, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] {
    const auto it = jobs_.find(id);
    return it == jobs_.end() || it->second->status.state != seen.state || it->second->status.progress != seen.progress;
  });
}

}  // namespace anthesis::studio
