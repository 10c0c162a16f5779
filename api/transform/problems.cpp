// GET /v1/problems/rotation: the lecture's two variants of rotation problems ("Вопрос: записать
// матричные формы преобразования") and deterministic random sets of the same kinds.
//
// Variant 2, problem 2 of the lecture says "по оси U" ("along the axis U"), an axis the lecture
// never defines. Problem 2.1 of the same variant rotates about Y, so 2.2 is read as the same
// rotation about the axis parallel to Y through the point (-5, -5, 5), as 1.2 is the X rotation
// of 1.1 through a point; both texts say so.
//
// Random sets use SplitMix64 (Steele, Lea, Flood 2014), not <random>'s distributions, whose
// results differ between standard libraries: the same seed gives the same set everywhere.
#include "api/transform/problems.h"

#include <array>
#include <cstdint>
#include <string_view>

#include "api/json_reader.h"

namespace shadelab::api {

namespace {

struct Spec {
    std::string id;
    std::string text_ru;
    std::string text_en;
    json request;
};

std::string int_text(long long v) { return std::to_string(v); }

std::string vec_text(const std::array<long long, 3>& v) {
    return "(" + int_text(v[0]) + ", " + int_text(v[1]) + ", " + int_text(v[2]) + ")";
}

json vec_json(const std::array<long long, 3>& v) { return json::array({v[0], v[1], v[2]}); }

using Vec = std::array<long long, 3>;

/// A problem about a named axis ("x", "y", "z"), optionally through a point.
Spec named_axis(std::string id, const Vec& point, char axis, long long angle_deg,
                const Vec* through, std::string_view note_ru = {}, std::string_view note_en = {}) {
    const char upper = static_cast<char>(axis - 'a' + 'A');
    Spec s;
    s.id = std::move(id);
    const std::string deg = int_text(angle_deg) + "°";
    if (!through) {
        s.text_ru = "Точка " + vec_text(point) + ". Повернуть вокруг оси " + upper + " на " + deg +
                    ". Записать матричную форму преобразования.";
        s.text_en = "Point " + vec_text(point) + ". Rotate it about the " + upper + " axis by " +
                    deg + ". Write the matrix form of the transformation.";
    } else {
        s.text_ru = "Точка " + vec_text(point) + ". Повернуть вокруг точки " + vec_text(*through) +
                    " по оси " + (note_ru.empty() ? std::string(1, upper) : std::string(note_ru)) +
                    " на " + deg + " (ось, параллельная оси " + upper +
                    ", проходит через эту точку). Записать матричную форму преобразования.";
        s.text_en = "Point " + vec_text(point) + ". Rotate it by " + deg + " about the axis " +
                    "parallel to the " + upper + " axis" +
                    (note_en.empty() ? std::string() : std::string(note_en)) +
                    " through the point " + vec_text(*through) +
                    ". Write the matrix form of the transformation.";
    }
    json rotation = {{"axis", std::string(1, axis)}, {"angle_deg", angle_deg}};
    if (through) rotation["through"] = vec_json(*through);
    s.request = {{"point", vec_json(point)}, {"rotation", std::move(rotation)}};
    return s;
}

/// A problem about an arbitrary axis through the origin.
Spec vector_axis(std::string id, const Vec& point, const Vec& axis, long long angle_deg) {
    Spec s;
    s.id = std::move(id);
    const std::string deg = int_text(angle_deg) + "°";
    s.text_ru = "Точка " + vec_text(point) + ". Повернуть вокруг оси " + vec_text(axis) + " на " +
                deg +
                " (ось проходит через начало координат). Записать матричную форму "
                "преобразования.";
    s.text_en = "Point " + vec_text(point) + ". Rotate it by " + deg + " about the axis " +
                vec_text(axis) +
                " through the origin. Write the matrix form of the "
                "transformation.";
    s.request = {{"point", vec_json(point)},
                 {"rotation", {{"axis", vec_json(axis)}, {"angle_deg", angle_deg}}}};
    return s;
}

std::vector<Spec> lecture_variant(int variant) {
    if (variant == 1) {
        const Vec c{5, 5, 5};
        return {named_axis("1.1", {10, 0, 10}, 'x', 60, nullptr),
                named_axis("1.2", {10, 0, 10}, 'x', 60, &c),
                vector_axis("1.3", {10, 0, 10}, {0, 3, 4}, 60)};
    }
    const Vec c{-5, -5, 5};
    return {named_axis("2.1", {1, 1, 10}, 'y', 60, nullptr),
            named_axis("2.2", {1, 1, 10}, 'y', 60, &c, "U (читается как ось Y)",
                       " (the lecture's \"axis U\", read as Y)"),
            vector_axis("2.3", {10, 0, 10}, {0, 5, 5}, 60)};
}

/// SplitMix64.
class SplitMix {
  public:
    explicit SplitMix(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    /// Uniform in lo..hi (the modulo bias is below 1e-17 for these small ranges).
    long long range(long long lo, long long hi) {
        return lo + static_cast<long long>(next() % static_cast<std::uint64_t>(hi - lo + 1));
    }

  private:
    std::uint64_t state_;
};

/// True when |v|² is a square times 1, 2, 3 or 6, so the unit axis is in Q(√2, √3).
bool exact_friendly(const Vec& v) {
    const long long n = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    for (long long k : {1, 2, 3, 6}) {
        if (n % k != 0) continue;
        long long q = n / k, m = 0;
        while (m * m < q) ++m;
        if (m * m == q) return true;
    }
    return false;
}

std::vector<Spec> random_set(std::uint64_t seed, int count) {
    SplitMix rng(seed);
    std::vector<Spec> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
        const std::string id = "r" + std::to_string(seed) + "." + std::to_string(i + 1);
        const Vec point{rng.range(-10, 10), rng.range(-10, 10), rng.range(-10, 10)};
        const long long angle = 15 * rng.range(1, 23);  // 15°..345°, never a whole turn
        const char axis = "xyz"[rng.range(0, 2)];
        switch (rng.range(0, 2)) {
            case 0:
                out.push_back(named_axis(id, point, axis, angle, nullptr));
                break;
            case 1: {
                Vec c{0, 0, 0};
                while (c == Vec{0, 0, 0})
                    c = {rng.range(-9, 9), rng.range(-9, 9), rng.range(-9, 9)};
                out.push_back(named_axis(id, point, axis, angle, &c));
                break;
            }
            default: {
                // An axis with at least two non-zero components and an exact unit vector.
                Vec a{1, 1, 1};
                for (int tries = 0; tries < 64; ++tries) {
                    const Vec v{rng.range(-5, 5), rng.range(-5, 5), rng.range(-5, 5)};
                    const int nonzero = (v[0] != 0) + (v[1] != 0) + (v[2] != 0);
                    if (nonzero >= 2 && exact_friendly(v)) {
                        a = v;
                        break;
                    }
                }
                out.push_back(vector_axis(id, point, a, angle));
                break;
            }
        }
    }
    return out;
}

json problems_json(const std::vector<Spec>& specs) {
    json arr = json::array();
    for (const auto& s : specs)
        arr.push_back(
            {{"id", s.id}, {"text_ru", s.text_ru}, {"text_en", s.text_en}, {"request", s.request}});
    return arr;
}

/// A decimal integer of only digits (no sign, no spaces) that fits in uint64.
std::optional<std::uint64_t> parse_unsigned(const std::string& s) {
    if (s.empty() || s.size() > 20) return std::nullopt;
    std::uint64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return std::nullopt;
        if (__builtin_mul_overflow(v, 10u, &v) ||
            __builtin_add_overflow(v, static_cast<unsigned>(c - '0'), &v))
            return std::nullopt;
    }
    return v;
}

}  // namespace

std::expected<nlohmann::json, Problem> rotation_problems(
    const std::map<std::string, std::string>& query, const Limits& limits) {
    Errors errors;
    for (const auto& [key, value] : query)
        if (key != "variant" && key != "seed" && key != "count")
            errors.add(pointer_join("", key),
                       "unknown query parameter (use variant=1|2, or seed=N&count=K)");
    const auto variant = query.find("variant");
    const auto seed = query.find("seed");
    const auto count = query.find("count");
    const std::string max_text = std::to_string(limits.max_random_problems);

    if (variant != query.end() && seed != query.end())
        errors.add("/seed", "give either variant (the lecture's sets) or seed (a random set)");
    if (variant != query.end()) {
        if (count != query.end())
            errors.add("/count", "only with seed: the lecture's variants have three problems");
        if (variant->second != "1" && variant->second != "2")
            errors.add("/variant", "must be 1 or 2 (the lecture's two variants), got \"" +
                                       variant->second.substr(0, 32) + "\"");
        if (!errors.empty()) return std::unexpected(errors.problem());
        const int v = variant->second == "1" ? 1 : 2;
        return json{{"variant", v}, {"problems", problems_json(lecture_variant(v))}};
    }
    if (seed == query.end()) {
        if (count != query.end()) errors.add("/count", "only with seed");
        errors.add("/variant",
                   "is required: variant=1|2 for the lecture's sets, or seed=N "
                   "(and count=1.." +
                       max_text + ") for a random set");
        return std::unexpected(errors.problem());
    }
    const auto seed_value = parse_unsigned(seed->second);
    if (!seed_value)
        errors.add("/seed", "must be a non-negative integer below 2^64, got \"" +
                                seed->second.substr(0, 32) + "\"");
    long long n = 10;
    if (count != query.end()) {
        const auto c = parse_unsigned(count->second);
        if (!c || *c < 1 || *c > static_cast<std::uint64_t>(limits.max_random_problems)) {
            errors.add("/count", "must be an integer in 1.." + max_text + ", got \"" +
                                     count->second.substr(0, 32) + "\"");
        } else {
            n = static_cast<long long>(*c);
        }
    } else if (limits.max_random_problems < 10) {
        n = limits.max_random_problems;
    }
    if (!errors.empty()) return std::unexpected(errors.problem());
    return json{{"seed", *seed_value},
                {"count", n},
                {"problems", problems_json(random_set(*seed_value, static_cast<int>(n)))}};
}

}  // namespace shadelab::api
