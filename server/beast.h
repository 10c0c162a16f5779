#pragma once
/// \file
/// Namespace aliases for Boost.Beast and Boost.Asio, as in the Beast examples.

#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange unincluded

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace shadelab::server {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

/// The request and response types of every route.
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

}  // namespace shadelab::server
