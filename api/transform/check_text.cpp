// The texts of POST /v1/check, English and Russian, built from the problem's own numbers.
#include "api/transform/check_text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "api/transform/problem_json.h"

namespace shadelab::api {

namespace {

using core::Mistake;
using core::Part;

std::string vec_text(glm::dvec3 v) {
    return "(" + format_number(v.x) + ", " + format_number(v.y) + ", " + format_number(v.z) + ")";
}

/// A number as a student reads it: up to 6 significant digits.
std::string short_number(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x == 0.0 ? 0.0 : x);
    return buf;
}

/// A share of the score: "0.5", "0.2", "0.0667".
std::string share_text(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return buf;
}

const core::Rotate* first_rotation(const core::TransformProblem& p) {
    for (const auto& s : p.steps)
        if (const auto* r = std::get_if<core::Rotate>(&s)) return r;
    return nullptr;
}

char axis_letter(const core::Rotate& r) {
    switch (r.axis) {
        case core::AxisKind::kX:
            return 'X';
        case core::AxisKind::kY:
            return 'Y';
        case core::AxisKind::kZ:
            return 'Z';
        default:
            return '?';
    }
}

std::string axis_phrase(Lang lang, const core::Rotate& r) {
    const bool named = r.axis != core::AxisKind::kArbitrary;
    const std::string axis = named ? std::string(1, axis_letter(r)) : vec_text(r.direction);
    if (lang == Lang::kEn) {
        if (!r.through) return named ? "the " + axis + " axis" : "the axis " + axis;
        return (named ? "the axis parallel to " + axis : "the axis " + axis) + " through " +
               vec_text(*r.through);
    }
    if (!r.through) return "оси " + axis;
    return (named ? "оси, параллельной " + axis + "," : "оси " + axis) + " проходящей через " +
           vec_text(*r.through);
}

std::string degrees_text(double angle_rad) { return format_degrees(angle_rad) + "°"; }

/// "pi/3", "2*pi/3", "pi", "7*pi/12" for a whole number of degrees; empty otherwise.
std::string pi_fraction(double angle_rad) {
    const auto k = core::multiple_of_15_deg(angle_rad);
    if (!k) return {};
    const long long deg = *k * 15;
    if (deg == 0) return "0";
    const long long g = std::gcd(deg < 0 ? -deg : deg, 180LL);
    const long long num = deg / g, den = 180 / g;
    std::string s = num == 1 ? "pi" : num == -1 ? "-pi" : std::to_string(num) + "*pi";
    if (den != 1) s += "/" + std::to_string(den);
    return s;
}

/// cos and sin of the angle, exactly when it is a multiple of 15°: "cos 60° = 1/2, sin 60° =
/// sqrt(3)/2".
std::string cos_sin_text(double angle_rad) {
    const std::string d = degrees_text(angle_rad);
    std::string c, s;
    if (const auto k = core::multiple_of_15_deg(angle_rad)) {
        c = core::to_python(core::cos_15_multiple(*k));
        s = core::to_python(core::sin_15_multiple(*k));
    } else {
        c = short_number(std::cos(angle_rad));
        s = short_number(std::sin(angle_rad));
    }
    return "cos " + d + " = " + c + ", sin " + d + " = " + s;
}

std::string convention_phrase(Lang lang, core::Convention c) {
    if (lang == Lang::kEn)
        return c == core::Convention::kColumn
                   ? "column vectors (p' = M·p, the translation in the last column)"
                   : "row vectors (p' = p·M, the translation in the last row)";
    return c == core::Convention::kColumn
               ? "векторы-столбцы (p' = M·p, перенос в последнем столбце)"
               : "векторы-строки (p' = p·M, перенос в последней строке)";
}

std::string entry_name(Lang lang, int index) {
    if (index >= 16) return std::string(1, "xyz"[index - 16]);
    const std::string r = std::to_string(index / 4 + 1), c = std::to_string(index % 4 + 1);
    return lang == Lang::kEn ? "row " + r + ", column " + c : "строка " + r + ", столбец " + c;
}

/// The wrong entries that mistake `m` alone changes.
std::vector<const core::EntryCheck*> changed_by(const CheckContext& ctx, Mistake m) {
    std::vector<const core::EntryCheck*> out;
    const auto alt = core::answer_with_mistake(ctx.problem, m);
    for (const auto& w : ctx.check.wrong) {
        if (!alt) {
            out.push_back(&w);
            continue;
        }
        const double v = w.index < 16 ? core::entry(alt->matrix, w.index / 4, w.index % 4)
                                      : (alt->point ? (*alt->point)[w.index - 16] : w.expected);
        if (std::fabs(v - w.expected) > ctx.tolerance) out.push_back(&w);
    }
    return out;
}

/// " Entries concerned: row 2, column 3 should be -sqrt(3)/2 (the answer has 0.866025); ..."
std::string entries_sentence(Lang lang, const CheckContext& ctx,
                             const std::vector<const core::EntryCheck*>& entries) {
    if (entries.empty()) return {};
    constexpr std::size_t kShown = 4;
    std::string s = lang == Lang::kEn ? " Entries concerned: " : " Затронутые элементы: ";
    for (std::size_t i = 0; i < entries.size() && i < kShown; ++i) {
        const auto& e = *entries[i];
        if (i > 0) s += "; ";
        if (lang == Lang::kEn)
            s += entry_name(lang, e.index) + " should be " + right_value_text(ctx.solution, e.index) +
                 " (the answer has " + short_number(e.got) + ")";
        else
            s += entry_name(lang, e.index) + ": верно " + right_value_text(ctx.solution, e.index) +
                 " (в ответе " + short_number(e.got) + ")";
    }
    if (entries.size() > kShown)
        s += (lang == Lang::kEn ? "; and " : "; и ещё ") + std::to_string(entries.size() - kShown) +
             (lang == Lang::kEn ? " more" : "");
    return s + ".";
}

std::string labels_text(const core::TransformProblem& p) {
    std::string s;
    for (std::size_t i = 0; i < p.steps.size(); ++i) {
        if (i > 0) s += ", ";
        s += step_label(p.steps[i]);
    }
    return s;
}

std::string t_label(glm::dvec3 c) {
    return "T(" + format_number(c.x) + "," + format_number(c.y) + "," + format_number(c.z) + ")";
}

/// The composite's translation (column form), exactly where it can be.
std::string translation_text(const CheckContext& ctx) {
    const bool column = ctx.problem.convention == core::Convention::kColumn;
    std::string s = "(";
    for (int i = 0; i < 3; ++i) {
        if (i > 0) s += ", ";
        s += right_value_text(ctx.solution, column ? i * 4 + 3 : 12 + i);
    }
    return s + ")";
}

std::string mistake_body(Lang lang, const CheckContext& ctx, Mistake m) {
    const auto& p = ctx.problem;
    const core::Rotate* r = first_rotation(p);
    const bool en = lang == Lang::kEn;
    const bool column = p.convention == core::Convention::kColumn;
    switch (m) {
        case Mistake::kTransposed:
            return en ? "The matrix is the transpose of the right one: it is written for the other "
                        "convention, but the problem uses " +
                            convention_phrase(lang, p.convention) + "."
                      : "Матрица транспонирована: она записана в другой конвенции, а в задаче " +
                            convention_phrase(lang, p.convention) + ".";
        case Mistake::kAngleSign: {
            if (!r) return {};
            const std::string a = degrees_text(r->angle_rad);
            const std::string minus = degrees_text(-r->angle_rad);
            const bool left = p.handedness == core::Handedness::kLeft;
            if (en)
                return "This is the rotation by " + minus + " instead of " + a + " about " +
                       axis_phrase(lang, *r) +
                       ": positive angles turn counter-clockwise seen from the axis' positive end "
                       "toward the origin (right-handed)" +
                       (left ? "; the problem is left-handed, so its matrix is that of " + minus
                             : std::string()) +
                       ". Check the signs of the sine terms (" + cos_sin_text(r->angle_rad) + ").";
            return "Это поворот на " + minus + " вместо " + a + " вокруг " + axis_phrase(lang, *r) +
                   ": положительный угол — поворот против часовой стрелки, если смотреть с "
                   "положительного конца оси на начало координат (правая система)" +
                   (left ? "; в задаче левая система, поэтому её матрица — матрица поворота на " +
                               minus
                         : std::string()) +
                   ". Проверьте знаки при синусах (" + cos_sin_text(r->angle_rad) + ").";
        }
        case Mistake::kRadiansForDegrees: {
            if (!r) return {};
            const std::string num = format_degrees(r->angle_rad);
            double wrapped = std::fmod(r->angle_rad * 180.0 / std::numbers::pi * 180.0 /
                                           std::numbers::pi,
                                       360.0);
            if (wrapped < 0) wrapped += 360.0;
            const std::string pf = pi_fraction(r->angle_rad);
            if (en)
                return "The angle " + num + " was used as " + num + " radians (about " +
                       short_number(wrapped) + "° once whole turns are removed), but the problem "
                       "gives " + degrees_text(r->angle_rad) +
                       (pf.empty() ? std::string() : ", which is " + pf + " rad") + ": convert "
                       "θ·π/180 first (" + cos_sin_text(r->angle_rad) + ").";
            return "Угол " + num + " взят как " + num + " радиан (около " + short_number(wrapped) +
                   "° без полных оборотов), а в задаче " + degrees_text(r->angle_rad) +
                   (pf.empty() ? std::string() : ", то есть " + pf + " рад") +
                   ": сначала переведите θ·π/180 (" + cos_sin_text(r->angle_rad) + ").";
        }
        case Mistake::kTranslationOrder: {
            if (r && r->through) {
                const glm::dvec3 c = *r->through;
                const std::string right =
                    column ? t_label(c) + "·R·" + t_label(-c) : t_label(-c) + "·R·" + t_label(c);
                const std::string wrong =
                    column ? t_label(-c) + "·R·" + t_label(c) : t_label(c) + "·R·" + t_label(-c);
                if (en)
                    return "The translations are in the wrong order. To rotate about " +
                           axis_phrase(lang, *r) +
                           ", move that point to the origin, rotate, and move it back: " + right +
                           " in the " + (column ? "column" : "row") + " convention; the answer is " +
                           wrong + ", the rotation about the parallel axis through " +
                           vec_text(-c) + ".";
                return "Переносы в неверном порядке. Чтобы повернуть вокруг " +
                       axis_phrase(lang, *r) +
                       ", перенесите эту точку в начало координат, поверните и перенесите обратно: " +
                       right + " (" + (column ? "векторы-столбцы" : "векторы-строки") +
                       "); в ответе " + wrong + " — поворот вокруг параллельной оси через " +
                       vec_text(-c) + ".";
            }
            if (en)
                return "The steps are multiplied in the reverse order: the list " +
                       labels_text(p) + " acts first step first, so its matrix is " +
                       (column ? "S_n·…·S_1 (the last step leftmost) with column vectors"
                               : "S_1·…·S_n (the first step leftmost) with row vectors") +
                       ".";
            return "Шаги перемножены в обратном порядке: список " + labels_text(p) +
                   " действует с первого шага, поэтому его матрица — " +
                   (column ? "S_n·…·S_1 (последний шаг слева) для векторов-столбцов"
                           : "S_1·…·S_n (первый шаг слева) для векторов-строк") +
                   ".";
        }
        case Mistake::kAxisNotNormalized: {
            const core::Rotate* raw = nullptr;
            for (const auto& s : p.steps)
                if (const auto* q = std::get_if<core::Rotate>(&s);
                    q && q->axis == core::AxisKind::kArbitrary)
                    raw = q;
            if (!raw) return {};
            const glm::dvec3 v = raw->direction;
            const double len2 = v.x * v.x + v.y * v.y + v.z * v.z;
            const double len = std::sqrt(len2);
            // |v| = |v|²·(1/|v|), exactly when 1/|v| is in the field: 5, 5*sqrt(2), sqrt(3).
            const core::Rational len2_exact = core::Rational::from_double(len2);
            const auto inv = core::inverse_sqrt(len2_exact);
            const core::Surd len_exact = inv ? core::Surd(len2_exact) * *inv : core::Surd();
            const std::string len_text = inv && len_exact.exact() ? core::to_python(len_exact)
                                                                  : short_number(len);
            std::string unit = "(";
            for (int i = 0; i < 3; ++i) {
                if (i > 0) unit += ", ";
                const core::Surd u =
                    inv ? core::Surd(core::Rational::from_double(v[i])) * *inv : core::Surd();
                unit += inv && u.exact() ? core::to_python(u) : short_number(v[i] / len);
            }
            unit += ")";
            if (en)
                return "The axis " + vec_text(v) + " was used without normalizing it: its length "
                       "is " + len_text + ", and Rodrigues' formula needs the unit vector " +
                       unit + ".";
            return "Ось " + vec_text(v) + " не нормирована: её длина " + len_text +
                   ", а формуле Родрига нужен единичный вектор " + unit + ".";
        }
        case Mistake::kInverse:
            if (en)
                return "The answer is the inverse transform: it undoes " + labels_text(p) +
                       " instead of applying them (the opposite angles and offsets, in the reverse "
                       "order).";
            return "В ответе обратное преобразование: оно отменяет " + labels_text(p) +
                   ", а не выполняет (противоположные углы и сдвиги в обратном порядке).";
        case Mistake::kTranslationMisplaced:
            if (en)
                return "The translation " + translation_text(ctx) + " is in the " +
                       (column ? "last row, where the row convention puts it; with column vectors "
                                 "(p' = M·p) it belongs in the last column, and the last row is "
                                 "0 0 0 1."
                               : "last column, where the column convention puts it; with row "
                                 "vectors (p' = p·M) it belongs in the last row, and the last "
                                 "column is 0, 0, 0, 1.");
            return "Перенос " + translation_text(ctx) + " стоит в " +
                   (column ? "последней строке, как в конвенции векторов-строк; для "
                             "векторов-столбцов (p' = M·p) его место — последний столбец, а "
                             "последняя строка — 0 0 0 1."
                           : "последнем столбце, как в конвенции векторов-столбцов; для "
                             "векторов-строк (p' = p·M) его место — последняя строка, а "
                             "последний столбец — 0, 0, 0, 1.");
        case Mistake::kThroughPointIgnored: {
            if (!r || !r->through) return {};
            const glm::dvec3 c = *r->through;
            const std::string right =
                column ? t_label(c) + "·R·" + t_label(-c) : t_label(-c) + "·R·" + t_label(c);
            if (en)
                return "This is the rotation about the parallel axis through the origin: the axis "
                       "passes through " + vec_text(c) +
                       ", so move that point to the origin first and back afterwards: " + right +
                       ".";
            return "Это поворот вокруг параллельной оси через начало координат, а ось проходит "
                   "через " + vec_text(c) +
                   ": сначала перенесите эту точку в начало координат, потом обратно: " + right +
                   ".";
        }
    }
    return {};
}

std::string mistake_short(Lang lang, Mistake m) {
    const bool en = lang == Lang::kEn;
    switch (m) {
        case Mistake::kTransposed:
            return en ? "the matrix is transposed (the other convention)"
                      : "матрица транспонирована (другая конвенция)";
        case Mistake::kAngleSign:
            return en ? "the rotation by the opposite angle" : "поворот на противоположный угол";
        case Mistake::kRadiansForDegrees:
            return en ? "degrees used as radians" : "градусы взяты как радианы";
        case Mistake::kTranslationOrder:
            return en ? "translations in the wrong order" : "переносы в неверном порядке";
        case Mistake::kAxisNotNormalized:
            return en ? "the axis not normalized" : "ось не нормирована";
        case Mistake::kInverse:
            return en ? "the inverse transform" : "обратное преобразование";
        case Mistake::kTranslationMisplaced:
            return en ? "the translation where the other convention puts it"
                      : "перенос на месте другой конвенции";
        case Mistake::kThroughPointIgnored:
            return en ? "the rotation about the origin, not about the axis through the point"
                      : "поворот вокруг оси через начало координат, а не через точку";
    }
    return {};
}

std::string part_short(Lang lang, Part p) {
    const bool en = lang == Lang::kEn;
    switch (p) {
        case Part::kMatrixMissing:
            return en ? "the matrix is missing" : "нет матрицы";
        case Part::kPointMissing:
            return en ? "the point is missing" : "нет точки";
        case Part::kMatrixShape:
            return en ? "the matrix is not 4×4" : "матрица не 4×4";
        case Part::kPointShape:
            return en ? "the point is not [x, y, z]" : "точка задана не тремя координатами";
    }
    return {};
}

}  // namespace

std::optional<Lang> language_from_accept(std::string_view header) {
    // Items "tag;q=0.8" separated by commas; the best q wins, the first on ties.
    std::optional<Lang> best;
    double best_q = 0.0;
    std::size_t pos = 0;
    while (pos <= header.size()) {
        std::size_t comma = header.find(',', pos);
        if (comma == std::string_view::npos) comma = header.size();
        std::string_view item = header.substr(pos, comma - pos);
        pos = comma + 1;
        std::string_view tag = item.substr(0, item.find(';'));
        while (!tag.empty() && std::isspace(static_cast<unsigned char>(tag.front())))
            tag.remove_prefix(1);
        while (!tag.empty() && std::isspace(static_cast<unsigned char>(tag.back())))
            tag.remove_suffix(1);
        double q = 1.0;
        if (const std::size_t qp = item.find("q="); qp != std::string_view::npos) {
            const std::string qs(item.substr(qp + 2, 5));
            char* end = nullptr;
            q = std::strtod(qs.c_str(), &end);
            if (end == qs.c_str() || !(q >= 0.0 && q <= 1.0)) q = 0.0;
        }
        std::string primary;
        for (char c : tag.substr(0, tag.find('-')))
            primary += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        std::optional<Lang> lang;
        if (primary == "ru") lang = Lang::kRu;
        if (primary == "en" || primary == "*") lang = Lang::kEn;
        if (lang && q > best_q) {
            best = lang;
            best_q = q;
        }
        if (comma == header.size()) break;
    }
    return best;
}

std::string entry_pointer(int index) {
    if (index < 16)
        return "/answer/matrix/" + std::to_string(index / 4) + "/" + std::to_string(index % 4);
    return "/answer/point/" + std::to_string(index - 16);
}

std::string right_value_text(const core::Solution& s, int index) {
    if (index < 16) {
        if (s.exact) return core::to_python((*s.exact)[static_cast<std::size_t>(index)]);
        return short_number(core::entry(s.matrix, index / 4, index % 4));
    }
    if (s.point_exact) return core::to_python((*s.point_exact)[static_cast<std::size_t>(index - 16)]);
    return s.point ? short_number((*s.point)[index - 16]) : std::string("?");
}

std::string mistake_message(Lang lang, const CheckContext& ctx, Mistake m) {
    return mistake_body(lang, ctx, m) + entries_sentence(lang, ctx, changed_by(ctx, m));
}

std::string part_message(Lang lang, const CheckContext& ctx, Part p) {
    const bool en = lang == Lang::kEn;
    const auto& pt = ctx.problem.point;
    std::string right_point = "(";
    for (int i = 0; i < 3; ++i) right_point += (i ? ", " : "") + right_value_text(ctx.solution, 16 + i);
    right_point += ")";
    switch (p) {
        case Part::kMatrixMissing:
            return en ? "The problem asks for the 4×4 matrix of the transformation, and the answer "
                        "gives none."
                      : "В задаче требуется матрица преобразования 4×4, а в ответе её нет.";
        case Part::kPointMissing:
            if (!pt) return {};
            return en ? "The problem asks for the image of the point " + vec_text(*pt) +
                            ", and the answer gives none."
                      : "В задаче требуется образ точки " + vec_text(*pt) +
                            ", а в ответе его нет.";
        case Part::kMatrixShape: {
            const bool column = ctx.problem.convention == core::Convention::kColumn;
            return en ? "The matrix has " + ctx.shape.matrix +
                            "; the problem asks for the 4×4 homogeneous matrix (the 3×3 rotation "
                            "block, the translation, and the fixed " +
                            (column ? "last row 0 0 0 1)." : "last column 0, 0, 0, 1).")
                      : "В матрице " + ctx.shape.matrix_ru +
                            "; в задаче требуется однородная матрица 4×4 (блок поворота 3×3, "
                            "перенос и " +
                            (column ? "последняя строка 0 0 0 1)." : "последний столбец 0, 0, 0, 1).");
        }
        case Part::kPointShape:
            return en ? "The point has " + std::to_string(ctx.shape.point_size) +
                            " coordinates; the problem asks for [x, y, z]."
                      : "У точки " + std::to_string(ctx.shape.point_size) +
                            " координат(ы); в задаче требуется [x, y, z].";
    }
    return {};
}

std::string_view loss_code(const core::Loss& loss) {
    switch (loss.kind) {
        case core::LossKind::kMistake:
            return core::mistake_code(*loss.mistake);
        case core::LossKind::kPart:
            return core::part_code(*loss.part);
        case core::LossKind::kEntriesWrong:
            return "entries_wrong";
        case core::LossKind::kEntriesCancelled:
            return "entries_cancelled";
        case core::LossKind::kFixedRowWrong:
            return "fixed_row_wrong";
        case core::LossKind::kNotCorrect:
            return "not_correct";
    }
    return "unknown";
}

std::string loss_message(Lang lang, const CheckContext& ctx, const core::Credit& credit,
                         const core::Loss& loss) {
    const bool en = lang == Lang::kEn;
    const std::string minus = "−" + share_text(loss.points);
    const std::string n = std::to_string(credit.entries_total);
    const std::string k = std::to_string(loss.entries.size());
    const bool capped = loss.points + 1e-12 < loss.deduction;
    const std::string cap =
        capped ? (en ? " (of " + share_text(loss.deduction) + ": no more was left)"
                     : " (из " + share_text(loss.deduction) + ": больше не оставалось)")
               : std::string();
    switch (loss.kind) {
        case core::LossKind::kMistake:
            return mistake_short(lang, *loss.mistake) + ": " + minus + cap;
        case core::LossKind::kPart:
            return part_short(lang, *loss.part) + ": " + minus + cap;
        case core::LossKind::kEntriesWrong:
            if (credit.policy == core::CreditPolicy::kPerMistake)
                return en ? "wrong entries that no known mistake explains (" + k +
                                "): the rest of the credit, " + minus
                          : "неверные элементы, которые не объясняет ни одна известная ошибка (" +
                                k + "): остаток баллов, " + minus;
            return en ? k + " of the " + n + " entries are wrong, 1/" + n + " each: " + minus
                      : k + " из " + n + " элементов неверны, по 1/" + n + ": " + minus;
        case core::LossKind::kEntriesCancelled: {
            std::string codes;
            for (Mistake m : credit.charged) codes += (codes.empty() ? "" : ", ") + std::string(core::mistake_code(m));
            return en ? k + " entries are right only because the mistakes (" + codes +
                            ") cancel there: no credit, " + minus
                      : k + " элементов верны только потому, что ошибки (" + codes +
                            ") там взаимно погасились: без баллов, " + minus;
        }
        case core::LossKind::kFixedRowWrong: {
            const bool column = ctx.problem.convention == core::Convention::kColumn;
            return en ? "the fixed " + std::string(column ? "last row (0 0 0 1)" : "last column (0, 0, 0, 1)") +
                            " has " + k + " wrong entries: the answer is not correct, but the "
                            "fixed entries carry no credit"
                      : "в фиксированной " +
                            std::string(column ? "последней строке (0 0 0 1)"
                                               : "последнем столбце (0, 0, 0, 1)") +
                            " неверных элементов: " + k +
                            "; ответ неверен, но за фиксированные элементы баллы не начисляются";
        }
        case core::LossKind::kNotCorrect: {
            std::string causes;
            for (Part p : ctx.check.parts) causes += (causes.empty() ? "" : "; ") + part_short(lang, p);
            for (Mistake m : ctx.check.diagnosis)
                causes += (causes.empty() ? "" : "; ") + mistake_short(lang, m);
            if (causes.empty())
                causes = en ? std::to_string(ctx.check.wrong.size()) + " wrong entries"
                            : "неверных элементов: " + std::to_string(ctx.check.wrong.size());
            return en ? "all or nothing: the answer is not correct (" + causes + "): " + minus
                      : "всё или ничего: ответ неверен (" + causes + "): " + minus;
        }
    }
    return {};
}

}  // namespace shadelab::api
