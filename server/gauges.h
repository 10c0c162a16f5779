#pragma once
/// \file
/// The gauges of GET /metrics: the state of the process sampled at scrape time (queue depth and
/// capacity, busy workers, open connections, in-flight requests, the drain flag, jobs by state,
/// bytes of kept results), in the Prometheus text exposition format (0.0.4). The counters and
/// histograms are Metrics' (metrics.h).

#include <string>

#include "server/app_state.h"

namespace shadelab::server {

/// The gauge lines, to append after Metrics::render().
std::string gauges_text(AppState& app);

}  // namespace shadelab::server
