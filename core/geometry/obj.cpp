#include "core/geometry/obj.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

namespace shadelab::core {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// Splits one line into white-space separated tokens (views into the line).
void tokenize(std::string_view line, std::vector<std::string_view>& tokens) {
    tokens.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) tokens.push_back(line.substr(start, i - start));
    }
}

bool parse_double(std::string_view s, double& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
}

bool parse_long(std::string_view s, long long& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
}

/// Resolves an OBJ index (1-based, or negative from the end) against `count` elements.
bool resolve(long long index, std::size_t count, std::size_t& out) {
    const auto n = static_cast<long long>(count);
    if (index > 0 && index <= n) {
        out = static_cast<std::size_t>(index - 1);
        return true;
    }
    if (index < 0 && -index <= n) {
        out = static_cast<std::size_t>(n + index);
        return true;
    }
    return false;
}

template <class F>
void for_each_line(std::string_view text, F&& f) {
    std::size_t start = 0;
    int number = 1;
    while (start <= text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string_view::npos) end = text.size();
        if (!f(text.substr(start, end - start), number)) return;
        start = end + 1;
        ++number;
    }
}

std::string_view keyword(std::string_view line) {
    std::size_t i = 0;
    while (i < line.size() && is_space(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    return line.substr(i, j - i);
}

}  // namespace

ObjCounts obj_counts(std::string_view text) noexcept {
    ObjCounts c;
    for_each_line(text, [&](std::string_view line, int) {
        const std::string_view k = keyword(line);
        if (k == "v") {
            ++c.positions;
        } else if (k == "f") {
            ++c.faces;
            // Corners: tokens after the keyword.
            bool in_token = false;
            bool first = true;
            for (char ch : line) {
                if (is_space(ch)) {
                    in_token = false;
                } else if (!in_token) {
                    in_token = true;
                    if (first)
                        first = false;
                    else
                        ++c.corners;
                }
            }
        }
        return true;
    });
    return c;
}

std::expected<Mesh, ObjError> parse_obj(std::string_view text, double max_coordinate) {
    std::vector<glm::dvec3> positions;
    std::vector<glm::dvec3> normals;
    Mesh mesh;
    // Mesh vertex of each (v, vn) pair; vn = -1 for "no normal".
    std::unordered_map<std::uint64_t, std::uint32_t> vertex_of;
    std::vector<std::string_view> tokens;
    std::vector<std::uint32_t> face;
    std::optional<ObjError> error;
    auto bad = [&](int line, std::string message) {
        error = ObjError{line, std::move(message)};
        return false;
    };

    for_each_line(text, [&](std::string_view line, int number) {
        if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
            line = line.substr(0, hash);
        tokenize(line, tokens);
        if (tokens.empty()) return true;
        const std::string_view k = tokens[0];
        if (k == "v" || k == "vn") {
            if (tokens.size() < 4) return bad(number, std::string(k) + " needs three coordinates");
            glm::dvec3 p;
            for (int i = 0; i < 3; ++i) {
                double value = 0;
                if (!parse_double(tokens[static_cast<std::size_t>(i) + 1], value))
                    return bad(number, "not a number: " + std::string(tokens[static_cast<std::size_t>(i) + 1]));
                if (!std::isfinite(value) || std::abs(value) > max_coordinate)
                    return bad(number, "coordinate out of range");
                p[i] = value;
            }
            (k == "v" ? positions : normals).push_back(p);
            return true;
        }
        if (k != "f") return true;  // vt, o, g, s, usemtl, mtllib, l, p ...: not used
        if (tokens.size() < 4) return bad(number, "a face needs at least three corners");
        face.clear();
        for (std::size_t i = 1; i < tokens.size(); ++i) {
            const std::string_view corner = tokens[i];
            // v, v/vt, v//vn, v/vt/vn
            const std::size_t s1 = corner.find('/');
            const std::string_view v_text = corner.substr(0, s1);
            std::string_view vn_text;
            if (s1 != std::string_view::npos) {
                const std::size_t s2 = corner.find('/', s1 + 1);
                if (s2 != std::string_view::npos) vn_text = corner.substr(s2 + 1);
            }
            long long v_index = 0;
            std::size_t v = 0;
            if (!parse_long(v_text, v_index))
                return bad(number, "bad vertex index: " + std::string(corner));
            if (!resolve(v_index, positions.size(), v))
                return bad(number, "vertex index " + std::string(v_text) + " out of range (" +
                                       std::to_string(positions.size()) + " vertices so far)");
            long long n_key = -1;
            if (!vn_text.empty()) {
                long long n_index = 0;
                std::size_t n = 0;
                if (!parse_long(vn_text, n_index))
                    return bad(number, "bad normal index: " + std::string(corner));
                if (!resolve(n_index, normals.size(), n))
                    return bad(number, "normal index " + std::string(vn_text) + " out of range (" +
                                           std::to_string(normals.size()) + " normals so far)");
                const glm::dvec3 nv = normals[n];
                if (nv.x == 0.0 && nv.y == 0.0 && nv.z == 0.0)
                    return bad(number, "normal " + std::string(vn_text) + " has zero length");
                n_key = static_cast<long long>(n);
            }
            const std::uint64_t key = (static_cast<std::uint64_t>(v) << 32) ^
                                      static_cast<std::uint64_t>(n_key + 1);
            auto [it, inserted] =
                vertex_of.try_emplace(key, static_cast<std::uint32_t>(mesh.positions.size()));
            if (inserted) {
                mesh.positions.push_back(positions[v]);
                mesh.normals.push_back(n_key < 0 ? glm::dvec3(0.0)
                                                 : normals[static_cast<std::size_t>(n_key)]);
            }
            face.push_back(it->second);
        }
        mesh.add_face(face);
        return true;
    });
    if (error) return std::unexpected(*error);
    bool any_normal = false;
    for (const glm::dvec3& n : mesh.normals) any_normal = any_normal || n != glm::dvec3(0.0);
    if (!any_normal) mesh.normals.clear();
    return mesh;
}

}  // namespace shadelab::core
