#include "server/job_backend.h"

#include <cstdio>

namespace shadelab::server {

api::Problem backend_unavailable_problem(const std::string& why) {
    api::Problem p;
    p.status = 503;
    p.title = "Service unavailable";
    p.detail = "the job store cannot be reached (" + why +
               "); retry after the Retry-After delay";
    return p;
}

std::string gauge_text(std::string_view name, std::string_view help, double value) {
    char number[64];
    std::snprintf(number, sizeof number, "%.17g", value);
    std::string out;
    out.append("# HELP ").append(name).append(" ").append(help).append("\n# TYPE ");
    out.append(name).append(" gauge\n").append(name).append(" ").append(number).append("\n");
    return out;
}

std::string counter_text(
    std::string_view name, std::string_view help, std::string_view label,
    std::initializer_list<std::pair<std::string_view, std::uint64_t>> samples) {
    std::string out;
    out.append("# HELP ").append(name).append(" ").append(help).append("\n# TYPE ");
    out.append(name).append(" counter\n");
    for (const auto& [value, count] : samples) {
        out.append(name);
        if (!label.empty()) out.append("{").append(label).append("=\"").append(value).append("\"}");
        out.append(" ").append(std::to_string(count)).append("\n");
    }
    return out;
}

std::string jobs_by_state_text(const std::array<std::size_t, 5>& counts) {
    std::string text = "# HELP shadelab_jobs Jobs held, by state.\n# TYPE shadelab_jobs gauge\n";
    for (std::size_t i = 0; i < counts.size(); ++i)
        text += "shadelab_jobs{state=\"" + std::string(job_state_name(static_cast<JobState>(i))) +
                "\"} " + std::to_string(counts[i]) + "\n";
    return text;
}

JobBackend::Submitted LocalJobBackend::submit(JobSubmission s) {
    return store_.submit(s.kind, std::move(s.task), std::move(s.etag), s.png, s.idempotency_key,
                         s.fingerprint, queue_, deadline_);
}

std::expected<std::optional<JobView>, api::Problem> LocalJobBackend::get(const std::string& id,
                                                                         bool /*with_result*/) {
    return store_.get(id);
}

JobBackend::ChangeStatus LocalJobBackend::cancel(const std::string& id,
                                                 std::optional<JobView>& view) {
    return store_.cancel(id, queue_, view);
}

std::string LocalJobBackend::metrics_text() {
    return gauge_text("shadelab_job_result_bytes", "Bytes of finished jobs kept.",
                      static_cast<double>(store_.result_bytes())) +
           jobs_by_state_text(store_.count_by_state());
}

}  // namespace shadelab::server
