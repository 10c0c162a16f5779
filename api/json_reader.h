#pragma once
/// \file
/// Reading request JSON into core value types with validation that names every bad field by its
/// JSON pointer. Every request parser in api/ is written with these, so that the rules (null means
/// absent, unknown fields are errors, numbers must be finite and in range) are the same everywhere.

#include <array>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "api/problem.h"

namespace shadelab::api {

using json = nlohmann::json;

/// Collects field errors while a request is read. A request is valid when none were added.
class Errors {
public:
    /// A field that is well-formed JSON but invalid (422).
    void add(std::string pointer, std::string message);
    /// A field over a configured limit (413 when it is the first error).
    void add_limit(std::string pointer, std::string message);
    [[nodiscard]] bool empty() const noexcept { return errors_.empty(); }
    /// The problem for all errors so far: 413 if the first was a limit, else 422. Up to 50 listed.
    [[nodiscard]] Problem problem() const;

private:
    std::vector<FieldError> errors_;
    bool first_is_limit_ = false;
};

/// One JSON object of a request. Each accessor marks its key as known; `finish()` reports every
/// key that no accessor asked for as "unknown field" (a misspelt `shadng` must not be ignored).
/// A JSON `null` reads as absent. A value that is not an object is reported once at construction.
class ObjectReader {
public:
    ObjectReader(const json& value, std::string pointer, Errors& errors);
    ObjectReader(const ObjectReader&) = delete;
    ObjectReader& operator=(const ObjectReader&) = delete;

    /// False when the value was not an object (already reported).
    [[nodiscard]] bool valid() const noexcept { return object_ != nullptr; }
    [[nodiscard]] const std::string& pointer() const noexcept { return pointer_; }
    [[nodiscard]] std::string ptr(std::string_view key) const { return pointer_join(pointer_, key); }
    [[nodiscard]] Errors& errors() noexcept { return errors_; }

    /// The value at `key` or nullptr when missing or null; marks the key known.
    const json* find(std::string_view key);
    /// As find(), but a missing key is reported as "required".
    const json* require(std::string_view key);
    /// True when the key is present and not null (does not mark it known).
    [[nodiscard]] bool has(std::string_view key) const;

    /// A finite number in [lo, hi]. Missing: `def`, or an error when def is empty (required).
    std::optional<double> number(std::string_view key, double lo, double hi,
                                 std::optional<double> def = std::nullopt);
    /// An integer in [lo, hi] (a JSON number with no fractional part).
    std::optional<long long> integer(std::string_view key, long long lo, long long hi,
                                     std::optional<long long> def = std::nullopt);
    std::optional<bool> boolean(std::string_view key, std::optional<bool> def = std::nullopt);
    /// One of `allowed`; the error lists them.
    std::optional<std::string> one_of(std::string_view key,
                                      std::initializer_list<std::string_view> allowed,
                                      std::optional<std::string> def = std::nullopt);
    std::optional<std::string> string(std::string_view key, std::size_t max_len,
                                      std::optional<std::string> def = std::nullopt);
    /// [x, y, z] of finite numbers.
    std::optional<glm::dvec3> vec3(std::string_view key,
                                   std::optional<glm::dvec3> def = std::nullopt);
    /// [r, g, b], each in 0..1.
    std::optional<glm::dvec3> color(std::string_view key,
                                    std::optional<glm::dvec3> def = std::nullopt);

    /// Reports unknown keys. Call once, after all accessors.
    void finish();

private:
    const json* object_ = nullptr;
    std::string pointer_;
    Errors& errors_;
    std::set<std::string, std::less<>> known_;
};

/// Free readers for values that are not object members (array elements). Each reports its own
/// error at `pointer` and returns nullopt on failure.
std::optional<double> read_number(const json& v, const std::string& pointer, Errors& errors,
                                  double lo, double hi);
std::optional<long long> read_integer(const json& v, const std::string& pointer, Errors& errors,
                                      long long lo, long long hi);
std::optional<glm::dvec2> read_vec2(const json& v, const std::string& pointer, Errors& errors,
                                    double lo, double hi);
std::optional<glm::dvec3> read_vec3(const json& v, const std::string& pointer, Errors& errors,
                                    double lo, double hi);
/// A JSON array (reported if not); returns nullptr when it is not one.
const json* read_array(const json& v, const std::string& pointer, Errors& errors,
                       std::size_t min_size = 0);

/// Coordinates and other untrusted reals are bounded so arithmetic on them stays finite.
inline constexpr double kMaxCoordinate = 1e9;

/// The JSON type name used in messages ("a number", "an object", ...).
std::string type_phrase(const json& v);

}  // namespace shadelab::api
