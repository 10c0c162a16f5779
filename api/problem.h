#pragma once
/// \file
/// RFC 9457 problem details: the one error shape every layer above core returns.

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace shadelab::api {

/// One bad field: a JSON pointer (RFC 6901) into the request and what is wrong there.
struct FieldError {
    std::string pointer;
    std::string message;
};

/// An HTTP-mappable error. `status` is the HTTP status (400, 413, 415, 422, ...).
struct Problem {
    int status = 422;
    std::string title;   ///< short, the same for every problem of this status and kind
    std::string detail;  ///< this occurrence, in words a client developer understands
    std::vector<FieldError> errors;
    std::string type = "about:blank";  ///< a URI; "about:blank" means "see the status"

    /// `{"type","title","status","detail","errors":[{"pointer","message"}]}`.
    [[nodiscard]] nlohmann::json to_json() const;
};

/// 400 malformed body (bad JSON, duplicate key, nesting too deep).
Problem bad_request(std::string detail, std::string pointer = "");
/// 413 body or dimensions over the limits.
Problem too_large(std::string detail, std::string pointer = "");
/// 422 one invalid field.
Problem invalid_field(std::string pointer, std::string message);

/// Escapes one reference token for a JSON pointer (`~` -> `~0`, `/` -> `~1`).
std::string pointer_token(std::string_view key);
/// `base + "/" + token`, token escaped.
std::string pointer_join(std::string_view base, std::string_view key);
std::string pointer_join(std::string_view base, std::size_t index);

}  // namespace shadelab::api
