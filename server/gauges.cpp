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
    text += app.jobs->metrics_text();
    text += app.cache.metrics_text();
    gauge("shadelab_memory_budget_bytes", "The memory budget of admitted work and kept results.",
          static_cast<double>(app.budget.capacity()));
    gauge("shadelab_memory_admitted_bytes", "Estimated bytes of queued and running work.",
          static_cast<double>(app.budget.admitted()));
    return text;
}

}  // namespace shadelab::server
