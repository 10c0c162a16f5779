#include "api/image_envelope.h"

#include "api/png_codec.h"

namespace shadelab::api {

std::string image_envelope(std::span<const std::uint8_t> png, int width, int height,
                           const nlohmann::json& stats) {
    const nlohmann::json envelope = {{"png_base64", base64_encode(png)},
                                     {"width", width},
                                     {"height", height},
                                     {"stats", stats}};
    return envelope.dump();
}

std::string image_envelope_etag(std::string_view png_etag) {
    std::string tag(png_etag);
    if (tag.size() >= 2 && tag.back() == '"') tag.insert(tag.size() - 1, "-json");
    // Weak: the envelope's stats (time_ms, threads) differ from run to run while the image is
    // the same, so its bytes are not identical (RFC 9110 8.8.1).
    if (!tag.starts_with("W/")) tag.insert(0, "W/");
    return tag;
}

}  // namespace shadelab::api
