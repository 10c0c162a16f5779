#include "api/json_parse.h"

#include <set>
#include <string>
#include <vector>

namespace shadelab::api {

namespace {

/// Thrown from the parser callback to stop parsing; never escapes this file.
struct Abort {
    Problem problem;
};

}  // namespace

std::expected<nlohmann::json, Problem> parse_json_strict(std::string_view text, int max_depth) {
    using json = nlohmann::json;
    // Track, per open container, its pointer and (for objects) the keys seen so far; the
    // callback runs on every event, so depth is checked before the subtree is parsed.
    struct Frame {
        bool is_object;
        std::string pointer;
        std::set<std::string> keys;
        std::size_t next_index = 0;
    };
    std::vector<Frame> stack;
    std::string pending_key;

    auto child_pointer = [&]() -> std::string {
        if (stack.empty()) return "";
        Frame& f = stack.back();
        if (f.is_object) return pointer_join(f.pointer, pending_key);
        return pointer_join(f.pointer, f.next_index);
    };

    json::parser_callback_t cb = [&](int /*depth*/, json::parse_event_t event, json& parsed) {
        switch (event) {
            case json::parse_event_t::object_start:
            case json::parse_event_t::array_start: {
                std::string ptr = child_pointer();
                if (static_cast<int>(stack.size()) + 1 > max_depth) {
                    throw Abort{bad_request("JSON nested deeper than " + std::to_string(max_depth) +
                                                " levels",
                                            ptr)};
                }
                stack.push_back(
                    Frame{event == json::parse_event_t::object_start, std::move(ptr), {}, 0});
                break;
            }
            case json::parse_event_t::key: {
                pending_key = parsed.get<std::string>();
                Frame& f = stack.back();
                if (!f.keys.insert(pending_key).second) {
                    throw Abort{bad_request("duplicate key \"" + pending_key + "\"",
                                            pointer_join(f.pointer, pending_key))};
                }
                break;
            }
            case json::parse_event_t::object_end:
            case json::parse_event_t::array_end:
                stack.pop_back();
                if (!stack.empty() && !stack.back().is_object) ++stack.back().next_index;
                break;
            case json::parse_event_t::value:
                if (!stack.empty() && !stack.back().is_object) ++stack.back().next_index;
                break;
        }
        return true;
    };

    try {
        return json::parse(text.begin(), text.end(), cb, /*allow_exceptions=*/true,
                           /*ignore_comments=*/false);
    } catch (const Abort& a) {
        return std::unexpected(a.problem);
    } catch (const json::parse_error& e) {
        return std::unexpected(bad_request(std::string("malformed JSON: ") + e.what()));
    } catch (const json::out_of_range& e) {
        return std::unexpected(bad_request(std::string("number out of range: ") + e.what()));
    } catch (const json::exception& e) {
        return std::unexpected(bad_request(std::string("malformed JSON: ") + e.what()));
    }
}

}  // namespace shadelab::api
