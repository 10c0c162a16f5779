// GET /v1/problems/rotation: the lecture's two variants of rotation problems ("Вопрос: записать
// матричные формы преобразования") and deterministic random sets of the same kinds.
//
// Variant 2, problem 2 of the lecture says "по оси U" ("along the axis U"), an axis the lecture
// never defines. Problem 2.1 of the same variant rotates about Y, so 2.2 is read as the same
// rotation about the axis parallel to Y through the point (-5, -5, 5), as 1.2 is the X rotation
// of 1.1 through a point; both texts say so.
//
// Random sets use SplitMix64 (Steele, Lea, Flood 2014), not <random>'s distributions, whose
// results differ between standard libraries: the same seed gives the same set everywhere. Per
// problem, in this order: the kind (unless `kinds` gives counts), then the angle, the point, and
// the centre (kind point: the axis letter, then three integers in -9..9) or the axis (kind
// arbitrary) — redrawn, from the angle on, until no set of up to three applicable mistakes hides
// itself (see hides_a_mistake). The test of a draw uses double arithmetic on sines and cosines
// snapped to the exact values of multiples of 15°, with a margin (0.01) far above rounding, so
// the accepted draws are the same on every machine.
#include "api/transform/problems.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "api/json_reader.h"
#include "api/transform/problem_json.h"
#include "core/transform/check.h"

namespace shadelab::api {

namespace {

struct Spec {
    std::string id;
    std::string kind;  ///< "x", "y", "z", "point", "arbitrary"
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
    s.kind = through ? "point" : std::string(1, axis);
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
    s.kind = "arbitrary";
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

/// The margin by which the answers under different sets of mistakes must differ (in some entry of
/// the matrix or the point) for a generated problem: far above the default tolerance 1e-3.
constexpr double kDistinctMargin = 0.01;

bool differ(const core::NumericAnswer& a, const core::NumericAnswer& b, bool with_point) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (std::fabs(a.matrix[c][r] - b.matrix[c][r]) > kDistinctMargin) return true;
    if (with_point && a.point && b.point)
        for (int i = 0; i < 3; ++i)
            if (std::fabs((*a.point)[i] - (*b.point)[i]) > kDistinctMargin) return true;
    return false;
}

}  // namespace

bool hides_a_mistake(const core::TransformProblem& problem) {
    const core::NumericAnswer right = core::solve_numeric(problem);
    // A point on the axis does not move: its image cannot show a wrong angle.
    if (problem.point && right.point) {
        const glm::dvec3 d = *right.point - *problem.point;
        if (std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)}) <= kDistinctMargin)
            return true;
    }
    const std::vector<core::Mistake> pool = core::applicable_mistakes(problem);
    // Every single mistake changes the matrix; every set of up to three (and the right answer)
    // gives its own answer, so the diagnosis of any of them is that set and nothing else.
    std::vector<core::NumericAnswer> answers{right};
    const std::size_t n = pool.size();
    for (std::size_t mask = 1; mask < (std::size_t{1} << n); ++mask) {
        if (std::popcount(mask) > static_cast<int>(core::kMaxMistakesCombined)) continue;
        std::vector<core::Mistake> pick;
        for (std::size_t b = 0; b < n; ++b)
            if (mask & (std::size_t{1} << b)) pick.push_back(pool[b]);
        auto alt = core::answer_with_mistakes(problem, pick);
        if (!alt) continue;
        if (pick.size() == 1 && !differ(*alt, right, false)) return true;
        answers.push_back(*alt);
    }
    for (std::size_t i = 0; i < answers.size(); ++i)
        for (std::size_t j = i + 1; j < answers.size(); ++j)
            if (!differ(answers[i], answers[j], true)) return true;
    return false;
}

namespace {

/// Draws of one problem before the generator gives up (never reached with the allowed angles:
/// a draw is rejected for a point or centre on the axis, which is rare).
constexpr int kMaxDraws = 200;

const char* const kKindNames[] = {"x", "y", "z", "point", "arbitrary"};

std::expected<std::vector<Spec>, std::string> random_set(std::uint64_t seed,
                                                         const RandomFilters& f) {
    SplitMix rng(seed);
    std::vector<std::string> order;  // the kinds with counts, expanded in the order listed
    for (std::size_t k = 0; k < f.kinds.size(); ++k)
        for (int c = 0; c < (f.counts.empty() ? 0 : f.counts[k]); ++c) order.push_back(f.kinds[k]);
    const int count = f.counts.empty() ? f.count : static_cast<int>(order.size());
    auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng.range(0, static_cast<long long>(n) - 1)); };
    std::vector<Spec> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
        const std::string id = "r" + std::to_string(seed) + "." + std::to_string(i + 1);
        const std::string kind =
            f.counts.empty() ? f.kinds[pick(f.kinds.size())] : order[static_cast<std::size_t>(i)];
        bool accepted = false;
        for (int draw = 0; draw < kMaxDraws && !accepted; ++draw) {
            const long long angle = f.angles[pick(f.angles.size())];
            const Vec point{rng.range(-10, 10), rng.range(-10, 10), rng.range(-10, 10)};
            Spec s;
            if (kind == "x" || kind == "y" || kind == "z") {
                s = named_axis(id, point, kind[0], angle, nullptr);
            } else if (kind == "point") {
                const char axis = "xyz"[rng.range(0, 2)];
                const Vec c{rng.range(-9, 9), rng.range(-9, 9), rng.range(-9, 9)};
                s = named_axis(id, point, axis, angle, &c);
            } else {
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
                s = vector_axis(id, point, a, angle);
            }
            Errors errors;
            const auto problem = read_transform_problem(s.request, "", errors);
            if (!problem || hides_a_mistake(*problem)) continue;
            out.push_back(std::move(s));
            accepted = true;
        }
        if (!accepted)
            return std::unexpected("no problem of kind " + kind + " with these angles avoids "
                                   "a mistake that cannot be seen in its answer");
    }
    return out;
}

json problems_json(const std::vector<Spec>& specs) {
    json arr = json::array();
    for (const auto& s : specs)
        arr.push_back({{"id", s.id},
                       {"kind", s.kind},
                       {"text_ru", s.text_ru},
                       {"text_en", s.text_en},
                       {"request", s.request}});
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

std::vector<int> allowed_angles() {
    std::vector<int> out;
    for (int a = 15; a <= 345; a += 15)
        if (a != 180) out.push_back(a);
    return out;
}

namespace {

std::vector<std::string> split_commas(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = s.find(',', start);
        out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

/// Most comma-separated items in `kinds` or `angles`.
constexpr std::size_t kMaxListItems = 64;

/// Reads `kinds` into f (names and, when given, counts); reports at /kinds.
void read_kinds(const std::string& text, RandomFilters& f, Errors& errors) {
    const auto items = split_commas(text);
    if (items.size() > kMaxListItems) {
        errors.add("/kinds", "has more than " + std::to_string(kMaxListItems) + " items");
        return;
    }
    f.kinds.clear();
    int with_count = 0;
    for (const auto& item : items) {
        const std::size_t colon = item.find(':');
        const std::string name = item.substr(0, colon);
        if (std::find(std::begin(kKindNames), std::end(kKindNames), name) == std::end(kKindNames)) {
            errors.add("/kinds", "unknown kind \"" + name.substr(0, 32) +
                                     "\" (kinds: x, y, z, point, arbitrary; optionally kind:n)");
            continue;
        }
        if (std::find(f.kinds.begin(), f.kinds.end(), name) != f.kinds.end()) {
            errors.add("/kinds", "lists " + name + " twice");
            continue;
        }
        f.kinds.push_back(name);
        if (colon == std::string::npos) {
            f.counts.push_back(0);
            continue;
        }
        ++with_count;
        const auto n = parse_unsigned(item.substr(colon + 1));
        if (!n || *n < 1 || *n > 1000) {
            errors.add("/kinds", "the count of " + name + " must be a positive integer, got \"" +
                                     item.substr(colon + 1, 32) + "\"");
            f.counts.push_back(0);
            continue;
        }
        f.counts.push_back(static_cast<int>(*n));
    }
    if (with_count == 0) {
        f.counts.clear();
    } else if (with_count != static_cast<int>(f.kinds.size())) {
        errors.add("/kinds", "give a count to every kind (x:2,point:1) or to none");
    }
}

void read_angles(const std::string& text, RandomFilters& f, Errors& errors) {
    const auto items = split_commas(text);
    if (items.size() > kMaxListItems) {
        errors.add("/angles", "has more than " + std::to_string(kMaxListItems) + " items");
        return;
    }
    const auto allowed = allowed_angles();
    f.angles.clear();
    for (const auto& item : items) {
        const auto a = parse_unsigned(item);
        if (!a || std::find(allowed.begin(), allowed.end(), static_cast<long long>(*a)) ==
                      allowed.end()) {
            errors.add("/angles",
                       "\"" + item.substr(0, 32) +
                           "\" is not an allowed angle: a multiple of 15 in 15..345 other than "
                           "180 (at 0, 180 and 360 the angle's sign and a transposition cannot "
                           "be seen)");
            continue;
        }
        f.angles.push_back(static_cast<int>(*a));
    }
}

}  // namespace

std::expected<nlohmann::json, Problem> rotation_problems(
    const std::map<std::string, std::string>& query, const Limits& limits) {
    Errors errors;
    for (const auto& [key, value] : query)
        if (key != "variant" && key != "seed" && key != "count" && key != "kinds" &&
            key != "angles")
            errors.add(pointer_join("", key),
                       "unknown query parameter (use variant=1|2, or seed=N with count, kinds "
                       "and angles)");
    const auto variant = query.find("variant");
    const auto seed = query.find("seed");
    const auto count = query.find("count");
    const auto kinds = query.find("kinds");
    const auto angles = query.find("angles");
    const std::string max_text = std::to_string(limits.max_random_problems);

    if (variant != query.end() && seed != query.end())
        errors.add("/seed", "give either variant (the lecture's sets) or seed (a random set)");
    if (variant != query.end()) {
        if (count != query.end())
            errors.add("/count", "only with seed: the lecture's variants have three problems");
        if (kinds != query.end()) errors.add("/kinds", "only with seed");
        if (angles != query.end()) errors.add("/angles", "only with seed");
        if (variant->second != "1" && variant->second != "2")
            errors.add("/variant", "must be 1 or 2 (the lecture's two variants), got \"" +
                                       variant->second.substr(0, 32) + "\"");
        if (!errors.empty()) return std::unexpected(errors.problem());
        const int v = variant->second == "1" ? 1 : 2;
        return json{{"variant", v}, {"problems", problems_json(lecture_variant(v))}};
    }
    if (seed == query.end()) {
        if (count != query.end()) errors.add("/count", "only with seed");
        if (kinds != query.end()) errors.add("/kinds", "only with seed");
        if (angles != query.end()) errors.add("/angles", "only with seed");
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
    RandomFilters f;
    f.kinds.assign(std::begin(kKindNames), std::end(kKindNames));
    for (int a : allowed_angles()) f.angles.push_back(a);
    if (kinds != query.end()) read_kinds(kinds->second, f, errors);
    if (angles != query.end()) read_angles(angles->second, f, errors);
    long long n = std::min<long long>(10, limits.max_random_problems);
    if (count != query.end()) {
        const auto c = parse_unsigned(count->second);
        if (!f.counts.empty()) {
            errors.add("/count", "not with counts in kinds: the set has the counts listed");
        } else if (!c || *c < 1 || *c > static_cast<std::uint64_t>(limits.max_random_problems)) {
            errors.add("/count", "must be an integer in 1.." + max_text + ", got \"" +
                                     count->second.substr(0, 32) + "\"");
        } else {
            n = static_cast<long long>(*c);
        }
    }
    if (!f.counts.empty()) {
        long long total = 0;
        for (int c : f.counts) total += c;
        if (total > limits.max_random_problems)
            errors.add("/kinds", "the counts add up to " + std::to_string(total) +
                                     ", more than the limit of " + max_text);
        n = total;
    }
    if (!errors.empty()) return std::unexpected(errors.problem());
    f.count = static_cast<int>(n);
    auto set = random_set(*seed_value, f);
    if (!set) {
        errors.add(kinds != query.end() ? "/kinds" : "/angles", set.error());
        return std::unexpected(errors.problem());
    }
    json angle_list = json::array();
    for (int a : f.angles) angle_list.push_back(a);
    return json{{"seed", *seed_value},
                {"count", n},
                {"kinds", f.kinds},
                {"angles", std::move(angle_list)},
                {"problems", problems_json(*set)}};
}

}  // namespace shadelab::api
