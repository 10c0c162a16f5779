#pragma once
/// \file
/// Writing a JSON answer straight into its text, for the answers that are built often and are
/// large (a transform answer has ~130 values and 80 strings): building a nlohmann::json tree and
/// dumping it costs a heap node per value and was two thirds of /v1/transform's work.
///
/// The text is byte for byte what `nlohmann::json::dump()` (compact, error_handler replace)
/// writes for the same document, so routes can switch between the two without a client seeing
/// it: numbers go through nlohmann's own double formatting, strings through the same escapes.
/// What dump() gets for free the caller must do: write an object's keys in sorted order
/// (nlohmann's objects are std::map) and each key once. Misuse (a value where a key is due, an
/// unbalanced end) is a programming error caught by SHADELAB_DCHECK in debug builds.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::api {

class JsonWriter {
  public:
    JsonWriter() { out_.reserve(4096); }

    JsonWriter& begin_object() { return open('{'); }
    JsonWriter& end_object() { return close('}'); }
    JsonWriter& begin_array() { return open('['); }
    JsonWriter& end_array() { return close(']'); }
    /// The key of the next value of the current object.
    JsonWriter& key(std::string_view name);

    JsonWriter& value(double x);  ///< not finite: null, as dump() writes it
    JsonWriter& value(std::int64_t n);
    JsonWriter& value(int n) { return value(static_cast<std::int64_t>(n)); }
    JsonWriter& value(bool b);
    JsonWriter& value(std::string_view s);
    JsonWriter& value(const char* s) { return value(std::string_view(s)); }
    JsonWriter& null();
    /// A value that is already JSON text (compact), such as another writer's result.
    JsonWriter& raw(std::string_view json_text);

    /// The text so far; complete once every begin has its end.
    [[nodiscard]] const std::string& text() const noexcept { return out_; }
    [[nodiscard]] std::string take() && { return std::move(out_); }

  private:
    JsonWriter& open(char bracket);
    JsonWriter& close(char bracket);
    void before_value();
    void write_string(std::string_view s);

    std::string out_;
    /// One entry per open container: true until its first element is written.
    std::vector<bool> first_;
    bool after_key_ = false;
};

}  // namespace shadelab::api
