// The OpenAPI document against what the parsers really accept, field by field:
// - every field of every request file in examples/ (render, fill, transform, check) must be
//   described in the document's schema for that route (so an extension such as the fill's
//   `seed_method` cannot be accepted but undocumented);
// - every property the document lists for a request body must be known to the parser (a probe
//   with that property never gets "unknown field"), and a property it does not list does.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "api/json_parse.h"
#include "api/operation.h"
#include "server/openapi_document.h"

namespace shadelab {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const json& document() {
    static const json doc = json::parse(server::openapi_document());
    return doc;
}

/// Follows a local `$ref` ("#/components/schemas/X").
const json& resolve(const json& schema) {
    if (schema.is_object() && schema.contains("$ref")) {
        const std::string ref = schema["$ref"].get<std::string>();
        return document().at(json::json_pointer(ref.substr(1)));
    }
    return schema;
}

/// Collects, into `missing`, the object keys of `value` that `schema` does not describe. Follows
/// properties, items, additionalProperties (maps such as `materials`) and the branches of
/// oneOf/anyOf/allOf (a key is described when some branch describes it).
void undocumented(const json& value, const json& schema_in, const std::string& pointer,
                  std::vector<std::string>& missing) {
    const json& schema = resolve(schema_in);
    if (!schema.is_object()) return;
    for (const char* comb : {"oneOf", "anyOf", "allOf"}) {
        // Combinators beside `properties` only constrain them (one of rotation / transforms).
        if (!schema.contains(comb) || schema.contains("properties")) continue;
        // Described if any branch leaves nothing missing.
        std::vector<std::string> best;
        bool first = true;
        for (const auto& branch : schema[comb]) {
            std::vector<std::string> m;
            undocumented(value, branch, pointer, m);
            if (first || m.size() < best.size()) best = m;
            first = false;
        }
        missing.insert(missing.end(), best.begin(), best.end());
        return;
    }
    if (value.is_object()) {
        const bool has_props = schema.contains("properties");
        for (auto it = value.begin(); it != value.end(); ++it) {
            const std::string child = pointer + "/" + it.key();
            if (has_props && schema["properties"].contains(it.key())) {
                undocumented(it.value(), schema["properties"][it.key()], child, missing);
            } else if (schema.contains("additionalProperties") &&
                       schema["additionalProperties"].is_object()) {
                undocumented(it.value(), schema["additionalProperties"], child, missing);
            } else if (has_props) {
                missing.push_back(child);
            }
        }
    } else if (value.is_array() && schema.contains("items") && schema["items"].is_object()) {
        std::size_t i = 0;
        for (const auto& item : value) {
            undocumented(item, schema["items"], pointer + "/" + std::to_string(i++), missing);
        }
    }
}

const json& schema_named(const std::string& name) {
    return document().at("components").at("schemas").at(name);
}

TEST(OpenApiFields, EveryFieldTheExamplesUseIsDocumented) {
    struct Folder {
        const char* dir;
        const char* schema_of_files;  // schema for most files in the folder
    };
    const fs::path root = fs::path(SHADELAB_SOURCE_DIR) / "examples";
    int checked = 0;
    for (const Folder f : {Folder{"fill", "FillRequest"}, Folder{"render", "RenderRequest"},
                           Folder{"transform", "TransformRequest"}}) {
        for (const auto& entry : fs::directory_iterator(root / f.dir)) {
            if (entry.path().extension() != ".json") continue;
            std::ifstream in(entry.path(), std::ios::binary);
            const json body = json::parse(std::string((std::istreambuf_iterator<char>(in)), {}));
            const std::string schema =
                body.contains("answer") ? "CheckRequest" : std::string(f.schema_of_files);
            std::vector<std::string> missing;
            undocumented(body, schema_named(schema), "", missing);
            for (const auto& m : missing)
                ADD_FAILURE() << entry.path().filename() << ": " << m << " is accepted by the "
                              << "service but not described in server/openapi.json (" << schema
                              << ")";
            ++checked;
        }
    }
    EXPECT_GE(checked, 20);
}

bool unknown_field_reported(api::Kind kind, const json& body, const std::string& pointer) {
    auto prepared = api::prepare(kind, body, api::Limits{});
    if (prepared) return false;
    for (const auto& e : prepared.error().errors)
        if (e.pointer == pointer && e.message == "unknown field") return true;
    return false;
}

TEST(OpenApiFields, EveryDocumentedRequestPropertyIsKnownToTheParser) {
    const std::pair<const char*, api::Kind> routes[] = {
        {"FillRequest", api::Kind::kFill},         {"RenderRequest", api::Kind::kRender},
        {"TransformRequest", api::Kind::kTransform}, {"CheckRequest", api::Kind::kCheck},
        {"CompareRequest", api::Kind::kCompare},
    };
    for (const auto& [schema, kind] : routes) {
        // The properties of the schema, or of all the branches of its oneOf.
        json props = json::object();
        const json& top = schema_named(schema);
        if (top.contains("properties")) props = top["properties"];
        for (const auto& branch : top.value("oneOf", json::array()))
            for (const auto& [name, prop] : resolve(branch).at("properties").items())
                if (!props.contains(name)) props[name] = prop;
        ASSERT_FALSE(props.empty()) << schema;
        for (auto it = props.begin(); it != props.end(); ++it) {
            // A member documented as always null (a batch's `point`) is known but refused.
            if (it.value().value("type", json()) == "null") continue;
            const json probe = {{it.key(), json::object({{"probe", true}})}};
            EXPECT_FALSE(unknown_field_reported(kind, probe, "/" + it.key()))
                << schema << " documents `" << it.key() << "` but the parser does not know it";
        }
        EXPECT_TRUE(unknown_field_reported(kind, {{"zz_not_documented", 1}}, "/zz_not_documented"))
            << schema;
    }
}

}  // namespace
}  // namespace shadelab
