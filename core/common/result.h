#pragma once
/// \file
/// `Result<T>`: the value of an operation that can fail for a reason the caller must handle
/// (a seed outside the image, a canceled run). Core throws nothing itself.

#include <expected>
#include <string>

namespace shadelab::core {

/// Why a core operation did not produce its value.
enum class ErrorCode {
    kInvalidArgument,  ///< input that no rule can give a meaning to (api validates first)
    kCanceled,         ///< the RunControl asked the operation to stop
};

/// A core failure: a code and a human-readable message (English).
struct Error {
    ErrorCode code;
    std::string message;
};

template <class T>
using Result = std::expected<T, Error>;

/// Shorthand for returning a failure: `return fail(ErrorCode::kCanceled, "...")`.
inline std::unexpected<Error> fail(ErrorCode code, std::string message) {
    return std::unexpected<Error>(Error{code, std::move(message)});
}

}  // namespace shadelab::core
