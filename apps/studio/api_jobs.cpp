// Long jobs over HTTP: their state as JSON or as a stream of server-sent events, cancel, and the
// result's bytes.
#include "api.h"
#include "core/check.h"

namespace anthesis::studio {
using nlohmann::json;

namespace {

json status_json(const JobStatus& s) {
  return {{"id", s.id}, {"kind", s.kind}, {"state", job_state_name(s.state)}, {"progress", s.progress},
          {"message", s.message}, {"seconds", s.seconds}};
}

}  // namespace

void add_job_routes(httplib::Server& server, Context& ctx) {
  server.Get(R"(/api/jobs/(\d{1,12}))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    JobStatus s;
    if (!ctx.jobs.status(req.matches[1], s)) return send_error(res, 404, "no job " + std::string(req.matches[1]));
    send_json(res, status_json(s));
  });

  // Server-sent events: one "data: {...}" a change of state or progress, the last when the job
  // ends; a client that closes the stream stops it.
  server.Get(R"(/api/jobs/(\d{1,12})/events)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    JobStatus s;
    if (!ctx.jobs.status(id, s)) return send_error(res, 404, "no job " + id);
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [&ctx, id, last = JobStatus{}, first = true](size_t, httplib::DataSink& sink) mutable {
      if (!first) ctx.jobs.wait_change(id, last, std::chrono::milliseconds(250));
      first = false;
      JobStatus now;
      if (!ctx.jobs.status(id, now)) {
        sink.done();
        return true;
      }
      if (now.state != last.state || now.progress != last.progress || now.state == JobState::Running) {
        const std::string event = "data: " + status_json(now).dump() + "\n\n";
        if (!sink.write(event.data(), event.size())) return false;
      }
      last = now;
      if (now.state != JobState::Running) sink.done();
      return true;
    });
  });

  server.Post(R"(/api/jobs/(\d{1,12})/cancel)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (!ctx.jobs.cancel(req.matches[1])) return send_error(res, 404, "no job " + std::string(req.matches[1]));
    send_json(res, {{"cancelling", req.matches[1]}}, 202);
  });

  server.Get(R"(/api/jobs/(\d{1,12})/result)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    JobStatus s;
    if (!ctx.jobs.status(req.matches[1], s)) return send_error(res, 404, "no job " + std::string(req.matches[1]));
    if (s.state != JobState::Done) return send_error(res, 409, "job " + s.id + " is " + job_state_name(s.state) + ": no result");
    JobOutput out;
    if (!ctx.jobs.take(s.id, out)) return send_error(res, 410, "the result of job " + s.id + " was fetched already");
    send_bytes(res, std::move(out.bytes), out.mime, out.filename);
  });
}

}  // namespace anthesis::studio
