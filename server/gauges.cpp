#include "server/gauges.h"

namespace shadelab::server {

std::string gauges_text(AppState& app) {
    std::string text;
    auto gauge = [&text](const char* name, const char* help, double value) {
        text += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " gauge\n" +
                name + " " + std::to_string(value) + "\n";
    };
    gauge("shadelab_queue_depth", "Work items waiting for a worker.",
          static_cast<double>(app.queue.depth()));
    gauge("shadelab_queue_capacity", "Work items the queue holds at most.",
          static_cast<double>(app.queue.capacity()));
    gauge("shadelab_workers_busy", "Workers running an item.",
          static_cast<double>(app.queue.running()));
    gauge("shadelab_workers", "Worker threads.", static_cast<double>(app.config.workers));
    gauge("shadelab_in_flight_requests", "Requests read and not yet answered.",
          static_cast<double>(app.in_flight.load()));
    gauge("shadelab_open_connections", "Open client connections.",
          static_cast<double>(app.connections_open.load()));
    gauge("shadelab_draining", "1 while shutting down.", app.draining ? 1.0 : 0.0);
    gauge("shadelab_job_result_bytes", "Bytes of finished jobs kept.",
          static_cast<double>(app.jobs.result_bytes()));
    const auto counts = app.jobs.count_by_state();
    text += "# HELP shadelab_jobs Jobs held, by state.\n# TYPE shadelab_jobs gauge\n";
    for (std::size_t i = 0; i < counts.size(); ++i)
        text += "shadelab_jobs{state=\"" + std::string(job_state_name(static_cast<JobState>(i))) +
                "\"} " + std::to_string(counts[i]) + "\n";
    return text;
}

}  // namespace shadelab::server
