#pragma once
/// \file
/// The asynchronous job routes: POST /v1/jobs (validate, then queue; 202 + Location), the status
/// resource, the result (with If-None-Match), cancel and delete. The jobs live in JobStore.

#include <string_view>

namespace shadelab::server {

class Exchange;

void submit_job(Exchange& ex, std::string_view query);  ///< POST /v1/jobs
void job_status(Exchange& ex, std::string_view query);  ///< GET /v1/jobs/{id}
void job_result(Exchange& ex, std::string_view query);  ///< GET /v1/jobs/{id}/result
void job_cancel(Exchange& ex, std::string_view query);  ///< POST /v1/jobs/{id}/cancel
void job_delete(Exchange& ex, std::string_view query);  ///< DELETE /v1/jobs/{id}

}  // namespace shadelab::server
