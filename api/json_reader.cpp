#include "api/json_reader.h"

#include <cmath>
#include <sstream>

namespace shadelab::api {

namespace {

std::string fmt(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

std::string range_text(double lo, double hi) { return fmt(lo) + ".." + fmt(hi); }

}  // namespace

std::string type_phrase(const json& v) {
    switch (v.type()) {
        case json::value_t::null: return "null";
        case json::value_t::boolean: return "a boolean";
        case json::value_t::string: return "a string";
        case json::value_t::array: return "an array";
        case json::value_t::object: return "an object";
        case json::value_t::binary: return "binary";
        case json::value_t::discarded: return "nothing";
        default: return "a number";
    }
}

// ---- Errors ---------------------------------------------------------------------------------

void Errors::add(std::string pointer, std::string message) {
    errors_.push_back({std::move(pointer), std::move(message)});
}

void Errors::add_limit(std::string pointer, std::string message) {
    if (errors_.empty()) first_is_limit_ = true;
    errors_.push_back({std::move(pointer), std::move(message)});
}

Problem Errors::problem() const {
    Problem p;
    p.status = first_is_limit_ ? 413 : 422;
    constexpr std::size_t kMaxListed = 50;
    for (std::size_t i = 0; i < errors_.size() && i < kMaxListed; ++i) p.errors.push_back(errors_[i]);
    if (!errors_.empty()) {
        const auto& first = errors_.front();
        p.detail = (first.pointer.empty() ? std::string("request") : first.pointer) + ": " +
                   first.message;
        if (errors_.size() > 1)
            p.detail += " (and " + std::to_string(errors_.size() - 1) + " more)";
    }
    return p;
}

// ---- Free readers ---------------------------------------------------------------------------

std::optional<double> read_number(const json& v, const std::string& pointer, Errors& errors,
                                  double lo, double hi) {
    if (!v.is_number()) {
        errors.add(pointer, "must be a number, got " + type_phrase(v));
        return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d)) {
        errors.add(pointer, "must be a finite number");
        return std::nullopt;
    }
    if (d < lo || d > hi) {
        errors.add(pointer, "must be in " + range_text(lo, hi) + ", got " + fmt(d));
        return std::nullopt;
    }
    return d;
}

std::optional<long long> read_integer(const json& v, const std::string& pointer, Errors& errors,
                                      long long lo, long long hi) {
    if (!v.is_number()) {
        errors.add(pointer, "must be an integer, got " + type_phrase(v));
        return std::nullopt;
    }
    long long value = 0;
    if (v.is_number_integer() && !v.is_number_unsigned()) {
        value = v.get<long long>();
    } else if (v.is_number_unsigned()) {
        const auto u = v.get<unsigned long long>();
        if (u > static_cast<unsigned long long>(hi)) {
            errors.add(pointer, "must be an integer in " + std::to_string(lo) + ".." +
                                    std::to_string(hi));
            return std::nullopt;
        }
        value = static_cast<long long>(u);
    } else {
        const double d = v.get<double>();
        if (!std::isfinite(d) || std::floor(d) != d || d < static_cast<double>(lo) ||
            d > static_cast<double>(hi)) {
            errors.add(pointer, "must be an integer in " + std::to_string(lo) + ".." +
                                    std::to_string(hi) + ", got " + fmt(d));
            return std::nullopt;
        }
        value = static_cast<long long>(d);
    }
    if (value < lo || value > hi) {
        errors.add(pointer, "must be an integer in " + std::to_string(lo) + ".." +
                                std::to_string(hi) + ", got " + std::to_string(value));
        return std::nullopt;
    }
    return value;
}

const json* read_array(const json& v, const std::string& pointer, Errors& errors,
                       std::size_t min_size) {
    if (!v.is_array()) {
        errors.add(pointer, "must be an array, got " + type_phrase(v));
        return nullptr;
    }
    if (v.size() < min_size) {
        errors.add(pointer, "must have at least " + std::to_string(min_size) + " elements");
        return nullptr;
    }
    return &v;
}

namespace {
template <int N>
bool read_fixed(const json& v, const std::string& pointer, Errors& errors, double lo, double hi,
                double* out) {
    if (!v.is_array() || v.size() != N) {
        errors.add(pointer, "must be an array of " + std::to_string(N) + " numbers, got " +
                                (v.is_array() ? std::to_string(v.size()) + " elements"
                                              : type_phrase(v)));
        return false;
    }
    bool ok = true;
    for (int i = 0; i < N; ++i) {
        auto d = read_number(v[static_cast<std::size_t>(i)],
                             pointer_join(pointer, static_cast<std::size_t>(i)), errors, lo, hi);
        if (d) out[i] = *d;
        else ok = false;
    }
    return ok;
}
}  // namespace

std::optional<glm::dvec2> read_vec2(const json& v, const std::string& pointer, Errors& errors,
                                    double lo, double hi) {
    double a[2];
    if (!read_fixed<2>(v, pointer, errors, lo, hi, a)) return std::nullopt;
    return glm::dvec2(a[0], a[1]);
}

std::optional<glm::dvec3> read_vec3(const json& v, const std::string& pointer, Errors& errors,
                                    double lo, double hi) {
    double a[3];
    if (!read_fixed<3>(v, pointer, errors, lo, hi, a)) return std::nullopt;
    return glm::dvec3(a[0], a[1], a[2]);
}

// ---- ObjectReader ---------------------------------------------------------------------------

ObjectReader::ObjectReader(const json& value, std::string pointer, Errors& errors)
    : pointer_(std::move(pointer)), errors_(errors) {
    if (value.is_object()) object_ = &value;
    else errors_.add(pointer_.empty() ? "" : pointer_, "must be an object, got " + type_phrase(value));
}

bool ObjectReader::has(std::string_view key) const {
    if (!object_) return false;
    auto it = object_->find(key);
    return it != object_->end() && !it->is_null();
}

const json* ObjectReader::find(std::string_view key) {
    if (!object_) return nullptr;
    known_.emplace(key);
    auto it = object_->find(key);
    if (it == object_->end() || it->is_null()) return nullptr;
    return &*it;
}

const json* ObjectReader::require(std::string_view key) {
    const json* v = find(key);
    if (!v && object_) errors_.add(ptr(key), "is required");
    return v;
}

std::optional<double> ObjectReader::number(std::string_view key, double lo, double hi,
                                           std::optional<double> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    return read_number(*v, ptr(key), errors_, lo, hi);
}

std::optional<long long> ObjectReader::integer(std::string_view key, long long lo, long long hi,
                                               std::optional<long long> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    return read_integer(*v, ptr(key), errors_, lo, hi);
}

std::optional<bool> ObjectReader::boolean(std::string_view key, std::optional<bool> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    if (!v->is_boolean()) {
        errors_.add(ptr(key), "must be true or false, got " + type_phrase(*v));
        return std::nullopt;
    }
    return v->get<bool>();
}

std::optional<std::string> ObjectReader::one_of(std::string_view key,
                                                std::initializer_list<std::string_view> allowed,
                                                std::optional<std::string> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    std::string list;
    for (auto a : allowed) {
        if (!list.empty()) list += ", ";
        list += "\"" + std::string(a) + "\"";
    }
    if (v->is_string()) {
        const auto& s = v->get_ref<const std::string&>();
        for (auto a : allowed)
            if (s == a) return s;
    }
    errors_.add(ptr(key), "must be one of " + list);
    return std::nullopt;
}

std::optional<std::string> ObjectReader::string(std::string_view key, std::size_t max_len,
                                                std::optional<std::string> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    if (!v->is_string()) {
        errors_.add(ptr(key), "must be a string, got " + type_phrase(*v));
        return std::nullopt;
    }
    const auto& s = v->get_ref<const std::string&>();
    if (s.size() > max_len) {
        errors_.add(ptr(key), "is longer than " + std::to_string(max_len) + " bytes");
        return std::nullopt;
    }
    return s;
}

std::optional<glm::dvec3> ObjectReader::vec3(std::string_view key, std::optional<glm::dvec3> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    return read_vec3(*v, ptr(key), errors_, -kMaxCoordinate, kMaxCoordinate);
}

std::optional<glm::dvec3> ObjectReader::color(std::string_view key, std::optional<glm::dvec3> def) {
    const json* v = def ? find(key) : require(key);
    if (!v) return def;
    return read_vec3(*v, ptr(key), errors_, 0.0, 1.0);
}

void ObjectReader::finish() {
    if (!object_) return;
    for (auto it = object_->begin(); it != object_->end(); ++it) {
        if (!known_.contains(it.key())) errors_.add(ptr(it.key()), "unknown field");
    }
}

}  // namespace shadelab::api
