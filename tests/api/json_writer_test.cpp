// JsonWriter against the reference it must equal: nlohmann::json::dump() of the same document.
#include "api/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

namespace shadelab::api {
namespace {

using json = nlohmann::json;

std::string reference(const json& j) {
    return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

/// Writes `j` through the writer (object keys in the tree's order, which is sorted).
void write(JsonWriter& w, const json& j) {
    switch (j.type()) {
        case json::value_t::object:
            w.begin_object();
            for (auto it = j.begin(); it != j.end(); ++it) {
                w.key(it.key());
                write(w, it.value());
            }
            w.end_object();
            return;
        case json::value_t::array:
            w.begin_array();
            for (const auto& e : j) write(w, e);
            w.end_array();
            return;
        case json::value_t::string: w.value(j.get_ref<const std::string&>()); return;
        case json::value_t::boolean: w.value(j.get<bool>()); return;
        case json::value_t::number_integer: w.value(j.get<std::int64_t>()); return;
        case json::value_t::number_float: w.value(j.get<double>()); return;
        default: w.null(); return;
    }
}

std::string written(const json& j) {
    JsonWriter w;
    write(w, j);
    return std::move(w).take();
}

TEST(JsonWriter, NumbersAreDumpsOwn) {
    const double inf = std::numeric_limits<double>::infinity();
    for (double x : {0.0, -0.0, 1.0, -1.0, 0.5, 0.1, 1.0 / 3.0, 6.830127018922193,
                     -1.8301270189221928, 1e-4, 1e-5, 1.5e-7, 1e15, 1e16, 1e17, 123456789012345678.0,
                     1e20, -1e300, 5e-324, 2.2250738585072014e-308,
                     std::numeric_limits<double>::max(), std::nan(""), inf, -inf}) {
        EXPECT_EQ(written(json(x)), reference(json(x))) << x;
        EXPECT_EQ(written(json::array({x, x})), reference(json::array({x, x}))) << x;
    }
    for (std::int64_t n : {std::int64_t{0}, std::int64_t{-1}, std::int64_t{42},
                           std::numeric_limits<std::int64_t>::min(),
                           std::numeric_limits<std::int64_t>::max()})
        EXPECT_EQ(written(json(n)), reference(json(n))) << n;
}

TEST(JsonWriter, StringsAreEscapedAsDumpDoes) {
    std::string all_bytes;
    for (int c = 1; c < 256; ++c) all_bytes += static_cast<char>(c);
    for (const std::string& s :
         {std::string(), std::string("plain"), std::string("q\"b\\s/"), std::string("\b\f\n\r\t"),
          std::string("\x01\x1f\x7f", 3), std::string("\\frac{\\sqrt{3}}{2}"),
          std::string("Закраска ✓"), std::string("bad \xff\xfe utf-8 \xc3"), all_bytes,
          std::string("nul\0inside", 10)}) {
        EXPECT_EQ(written(json(s)), reference(json(s))) << s;
    }
}

/// Random documents: nested objects and arrays of every value kind.
json random_document(std::mt19937_64& rng, int depth) {
    std::uniform_int_distribution<int> kind(0, depth > 3 ? 4 : 6);
    switch (kind(rng)) {
        case 0: return nullptr;
        case 1: return std::bernoulli_distribution(0.5)(rng);
        case 2: return static_cast<std::int64_t>(rng()) >> (rng() % 64);
        case 3: {
            // Doubles across the exponent range, and short decimals like an answer's.
            if (rng() % 2) return std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng),
                                             static_cast<int>(rng() % 200) - 100);
            return static_cast<double>(static_cast<int>(rng() % 20001) - 10000) / 8.0;
        }
        case 4: {
            std::string s;
            const auto n = rng() % 12;
            for (std::size_t i = 0; i < n; ++i) s += static_cast<char>(rng() % 256);
            return s;
        }
        case 5: {
            json a = json::array();
            const auto n = rng() % 5;
            for (std::size_t i = 0; i < n; ++i) a.push_back(random_document(rng, depth + 1));
            return a;
        }
        default: {
            json o = json::object();
            const auto n = rng() % 5;
            for (std::size_t i = 0; i < n; ++i)
                o[std::string(1, static_cast<char>('a' + rng() % 26)) + std::to_string(rng() % 9)] =
                    random_document(rng, depth + 1);
            return o;
        }
    }
}

TEST(JsonWriter, RandomDocumentsEqualDump) {
    std::mt19937_64 rng(11);
    for (int i = 0; i < 5000; ++i) {
        const json doc = random_document(rng, 0);
        ASSERT_EQ(written(doc), reference(doc)) << i;
    }
}

TEST(JsonWriter, RawEmbedsAnotherDocument) {
    JsonWriter inner;
    inner.begin_object().key("a").value(1).end_object();
    JsonWriter w;
    w.begin_array().raw(inner.text()).value("x").end_array();
    EXPECT_EQ(w.text(), R"([{"a":1},"x"])");
}

}  // namespace
}  // namespace shadelab::api
