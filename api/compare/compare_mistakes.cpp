// The listed mistakes of POST /v1/compare and their default messages, English and Russian.
#include "api/compare/compare_mistakes.h"

#include <cstdio>
#include <string_view>
#include <utility>

#include "api/problem.h"

namespace shadelab::api {

namespace {

bool valid_code(const std::string& code) {
    if (code.empty() || code.size() > kMaxMistakeCode) return false;
    if (!(code[0] >= 'a' && code[0] <= 'z')) return false;
    for (char c : code)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
    return true;
}

void collect_changes(const json& target, const json& patch, const std::string& pointer,
                     std::vector<PatchChange>& out) {
    for (auto it = patch.begin(); it != patch.end(); ++it) {
        const std::string p = pointer_join(pointer, it.key());
        const json* asked = nullptr;
        if (target.is_object())
            if (auto t = target.find(it.key()); t != target.end()) asked = &*t;
        // An object patch merges into an object (RFC 7386): its leaves are the changes.
        if (it->is_object() && asked && asked->is_object()) {
            collect_changes(*asked, *it, p, out);
            continue;
        }
        json before = asked ? *asked : json(nullptr);
        json after = *it;
        if (after.is_object()) {  // an object patch onto a non-object: the merged value
            json merged = json::object();
            merged.merge_patch(after);
            after = std::move(merged);
        }
        if (before != after) out.push_back({p, std::move(before), std::move(after)});
    }
}

std::string fixed(double x, int digits) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", digits, x == 0.0 ? 0.0 : x);
    return buf;
}

/// "shading" for "/shading", "attenuation.enabled" for "/attenuation/enabled".
std::string parameter_name(const std::string& pointer) {
    std::string s = pointer.starts_with("/") ? pointer.substr(1) : pointer;
    for (char& c : s)
        if (c == '/') c = '.';
    return s;
}

std::string value_text(Lang lang, const json& v) {
    if (v.is_null()) return lang == Lang::kEn ? "not set" : "не задано";
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    if (s.size() > 60) return lang == Lang::kEn ? "another value" : "другое значение";
    return s;
}

std::string changes_text(Lang lang, const std::vector<PatchChange>& changes) {
    std::string out;
    for (const auto& c : changes) {
        if (!out.empty()) out += "; ";
        out += parameter_name(c.pointer) + " = " + value_text(lang, c.instead) +
               (lang == Lang::kEn ? " instead of " : " вместо ") + value_text(lang, c.asked);
    }
    return out;
}

struct Shading {
    std::string_view name, en, ru, how_en, how_ru;
};

constexpr Shading kShadings[] = {
    {"flat", "flat shading", "однотонная закраска",
     "Flat shading evaluates the lighting model once per face, at its centroid with the face's "
     "normal, so each face has one colour.",
     "Однотонная закраска вычисляет модель освещения один раз на грань, в её центре с нормалью "
     "грани, поэтому каждая грань одного цвета."},
    {"gouraud", "Gouraud shading", "закраска Гуро",
     "Gouraud shading evaluates the lighting model at the vertices and interpolates the colours "
     "across each face, so a highlight between the vertices is smeared or lost.",
     "Закраска Гуро вычисляет модель освещения в вершинах и интерполирует цвета по грани, "
     "поэтому блик между вершинами размывается или пропадает."},
    {"phong", "Phong shading", "закраска Фонга",
     "Phong shading interpolates the normals across each face, renormalizes them and evaluates "
     "the lighting model at every pixel.",
     "Закраска Фонга интерполирует нормали по грани, нормирует их и вычисляет модель освещения "
     "в каждом пикселе."},
};

const Shading* shading(std::string_view name) {
    for (const auto& s : kShadings)
        if (s.name == name) return &s;
    return nullptr;
}

/// The explanation of a code this catalogue knows; empty for the others.
std::string explanation(Lang lang, const std::string& code) {
    const bool en = lang == Lang::kEn;
    // <used>_for_<asked> with two shading models.
    if (const auto pos = code.find("_for_"); pos != std::string::npos) {
        const Shading* used = shading(std::string_view(code).substr(0, pos));
        const Shading* asked = shading(std::string_view(code).substr(pos + 5));
        if (used && asked && used != asked) {
            if (en)
                return "The image was made with " + std::string(used->en) + " where " +
                       std::string(asked->en) + " was asked. " + std::string(asked->how_en) +
                       " " + std::string(used->how_en);
            return "Изображение построено методом «" + std::string(used->ru) +
                   "», а требовался метод «" +
                   std::string(asked->ru) + "». " + std::string(asked->how_ru) + " " +
                   std::string(used->how_ru);
        }
    }
    if (code == "seed_for_parity")
        return en ? "A seed fill was used where the parity (even-odd) fill was asked: the parity "
                    "fill colours a pixel when its centre is inside the polygon by the even-odd "
                    "crossing rule, whatever is connected to what."
                  : "Использовано заполнение с затравкой, а требовалось заполнение по контролю "
                    "чётности: оно закрашивает пиксель, когда его центр внутри многоугольника по "
                    "правилу чётности числа пересечений, независимо от связности.";
    if (code == "parity_for_seed")
        return en ? "The parity (even-odd) fill was used where a seed fill was asked: a seed fill "
                    "grows from the seed pixel through its connected neighbours up to the "
                    "boundary, so only the region of the seed is filled."
                  : "Использовано заполнение по контролю чётности, а требовалось заполнение с "
                    "затравкой: оно растёт от затравочного пикселя через связных соседей до "
                    "границы, поэтому закрашивается только область затравки.";
    if (code == "connectivity_8_for_4")
        return en ? "An 8-connected fill was used where a 4-connected one was asked: an "
                    "8-connected fill also steps to the diagonal neighbours, so it leaks through "
                    "the diagonal gaps of a 4-connected boundary."
                  : "Использовано 8-связное заполнение, а требовалось 4-связное: 8-связное "
                    "заполнение переходит и к диагональным соседям, поэтому просачивается через "
                    "диагональные щели 4-связной границы.";
    if (code == "connectivity_4_for_8")
        return en ? "A 4-connected fill was used where an 8-connected one was asked: a 4-connected "
                    "fill steps only to the four side neighbours, so it stops at the diagonal "
                    "passages an 8-connected fill goes through."
                  : "Использовано 4-связное заполнение, а требовалось 8-связное: 4-связное "
                    "заполнение переходит только к четырём соседям по сторонам, поэтому "
                    "останавливается у диагональных проходов, которые проходит 8-связное.";
    if (code == "no_attenuation")
        return en ? "The light was not attenuated with distance although attenuation was asked: "
                    "each point light's term is divided by (d + K), d the distance to the viewer."
                  : "Свет не ослаблен с расстоянием, хотя ослабление требовалось: вклад каждого "
                    "точечного источника делится на (d + K), где d — расстояние до наблюдателя.";
    if (code == "attenuation_not_asked")
        return en ? "The light was attenuated with distance although no attenuation was asked: "
                    "without it the factor 1 / (d + K) is 1."
                  : "Свет ослаблен с расстоянием, хотя ослабление не требовалось: без него "
                    "множитель 1 / (d + K) равен 1.";
    return {};
}

/// The words of figures_text in one language, in the order its sentence uses them.
struct FiguresWords {
    const char* against_asked;
    const char* of;
    const char* pixels;
    const char* differ;
    const char* largest;
    const char* db;
    const char* against_changed;
    const char* identical;
};

constexpr FiguresWords kFiguresEn{"Against the asked image, ",
                                  " of ",
                                  " pixels (",
                                  " %) differ by more than ",
                                  ", the largest difference is ",
                                  " dB",
                                  "; against the image with that change, PSNR ",
                                  "; it is identical to the image with that change."};
constexpr FiguresWords kFiguresRu{"По сравнению с требуемым изображением ",
                                  " из ",
                                  " пикселей (",
                                  " %) отличаются больше чем на ",
                                  ", наибольшая разница ",
                                  " дБ",
                                  "; по сравнению с изображением с этим изменением PSNR ",
                                  "; оно совпадает с изображением с этим изменением."};

std::string figures_text(Lang lang, const core::CompareResult& asked,
                         const core::CompareResult& matched, const core::CompareOptions& options) {
    const FiguresWords& w = lang == Lang::kEn ? kFiguresEn : kFiguresRu;
    const std::string failed = std::to_string(asked.pixels_failed);
    const std::string total = std::to_string(std::int64_t(asked.width) * asked.height);
    const std::string percent = fixed(asked.percent_failed, 2);
    char threshold_buf[32];
    std::snprintf(threshold_buf, sizeof threshold_buf, "%g", options.threshold);
    const std::string threshold = threshold_buf;
    const std::string max_error = fixed(asked.max_error, 3);
    std::string s = w.against_asked + failed + w.of + total + w.pixels + percent + w.differ +
                    threshold + w.largest + max_error;
    if (asked.psnr) s += " (PSNR " + fixed(*asked.psnr, 1) + w.db + ")";
    s += matched.psnr ? w.against_changed + fixed(*matched.psnr, 1) + w.db + "." : w.identical;
    return s;
}

}  // namespace

std::vector<PatchChange> patch_changes(const json& request, const json& patch) {
    std::vector<PatchChange> out;
    if (patch.is_object()) collect_changes(request, patch, "", out);
    return out;
}

std::vector<CompareMistake> read_mistakes(const json* mistakes, Kind kind, const json& request,
                                          const Limits& limits, Errors& errors) {
    std::vector<CompareMistake> out;
    std::vector<std::string> codes;  // of every listed mistake, valid or not
    if (!mistakes) return out;
    const json* list = read_array(*mistakes, "/mistakes", errors);
    if (!list) return out;
    if (list->size() > kMaxCompareMistakes) {
        errors.add("/mistakes", "lists " + std::to_string(list->size()) +
                                    " mistakes; at most " + std::to_string(kMaxCompareMistakes));
        return out;
    }
    for (std::size_t i = 0; i < list->size(); ++i) {
        ObjectReader r((*list)[i], pointer_join("/mistakes", i), errors);
        if (!r.valid()) continue;
        auto code = r.string("code", kMaxMistakeCode);
        const json* patch = r.require("request_patch");
        auto message = r.string("message", kMaxMistakeMessage, std::string());
        r.finish();
        if (code && !valid_code(*code)) {
            errors.add(r.ptr("code"), "must be 1 to " + std::to_string(kMaxMistakeCode) +
                                          " of a-z, 0-9 and _, starting with a letter");
            code.reset();
        }
        for (std::size_t j = 0; code && j < codes.size(); ++j)
            if (codes[j] == *code) {
                errors.add(r.ptr("code"), "repeats the code of /mistakes/" + std::to_string(j));
                code.reset();
            }
        codes.push_back(code ? *code : std::string());
        if (!patch) continue;
        if (!patch->is_object()) {
            errors.add(r.ptr("request_patch"),
                       "must be an object (an RFC 7386 merge patch of /request), got " +
                           type_phrase(*patch));
            continue;
        }
        CompareMistake m;
        m.changes = patch_changes(request, *patch);
        if (m.changes.empty()) {
            errors.add(r.ptr("request_patch"), "changes nothing in /request");
            continue;
        }
        json patched = request;
        patched.merge_patch(*patch);
        auto prepared = prepare(kind, patched, limits);
        if (!prepared) {
            const Problem& p = prepared.error();
            if (p.status != 413 && p.status != 422) {
                errors.add(r.ptr("request_patch"), p.detail);
                continue;
            }
            const std::string base = r.ptr("request_patch");
            for (const auto& e : p.errors) {
                if (p.status == 413) errors.add_limit(base + e.pointer, e.message);
                else errors.add(base + e.pointer, "the patched request: " + e.message);
            }
            if (p.errors.empty()) errors.add(base, "the patched request: " + p.detail);
            continue;
        }
        if (!code) continue;
        m.code = *code;
        if (message && !message->empty()) m.message = *message;
        m.reference = std::move(*prepared);
        out.push_back(std::move(m));
    }
    return out;
}

std::string default_mistake_message(Lang lang, const CompareMistake& mistake,
                                    const core::CompareResult& asked,
                                    const core::CompareResult& matched,
                                    const core::CompareOptions& options) {
    std::string s = lang == Lang::kEn
                        ? "Your image matches the asked scene with " +
                              changes_text(lang, mistake.changes) + "."
                        : "Ваше изображение совпадает с заданной сценой, в которой " +
                              changes_text(lang, mistake.changes) + ".";
    if (const std::string why = explanation(lang, mistake.code); !why.empty()) s += " " + why;
    return s + " " + figures_text(lang, asked, matched, options);
}

json mistake_json(Lang lang, const CompareMistake& mistake, const core::CompareResult& asked,
                  const core::CompareResult& matched, const core::CompareOptions& options) {
    json changes = json::array();
    for (const auto& c : mistake.changes)
        changes.push_back({{"pointer", c.pointer}, {"asked", c.asked}, {"instead", c.instead}});
    return {
        {"code", mistake.code},
        {"message", mistake.message ? *mistake.message
                                    : default_mistake_message(lang, mistake, asked, matched,
                                                              options)},
        {"message_source", mistake.message ? "request" : "default"},
        {"changes", std::move(changes)},
        {"psnr", matched.psnr ? json(*matched.psnr) : json(nullptr)},
        {"max_error", matched.max_error},
        {"pixels_failed", matched.pixels_failed},
        {"percent_failed", matched.percent_failed},
    };
}

}  // namespace shadelab::api
