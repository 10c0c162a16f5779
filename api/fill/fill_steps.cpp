#include "api/fill/fill_steps.h"

namespace shadelab::api {

using nlohmann::json;

bool StepsRecorder::count(std::int64_t n) {
    events_ += n;
    return events_ <= kStepsMaxEvents;
}

void StepsRecorder::begin(std::size_t index, std::optional<glm::ivec2> seed) {
    Fill f;
    f.index = index;
    f.seed = seed;
    fills_.push_back(std::move(f));
    stack_size_ = 0;
    // The parity edge table is listed with the fill.
    if (scene_.algorithm == core::FillAlgorithm::kParity && !scene_.image &&
        index < scene_.shapes.size()) {
        std::int64_t n = 0;
        for (const auto& c : scene_.shapes[index].contours) n += static_cast<std::int64_t>(c.size());
        count(n);
    }
}

void StepsRecorder::row(int y, std::span<const core::EdgeCrossing> crossings) {
    if (fills_.empty() || !count(static_cast<std::int64_t>(crossings.size()))) return;
    Row r;
    r.y = y;
    r.crossings.reserve(crossings.size());
    for (const auto& c : crossings) r.crossings.push_back({c.x, c.edge});
    fills_.back().rows.push_back(std::move(r));
}

void StepsRecorder::span(int y, int x0, int x1, const core::EdgeCrossing& left,
                         const core::EdgeCrossing& right) {
    if (fills_.empty() || !count()) return;
    auto& rows = fills_.back().rows;
    if (rows.empty() || rows.back().y != y) return;
    Row& r = rows.back();
    // An edge crosses a row once, so its number finds the crossing.
    auto index_of = [&r](std::uint32_t edge) {
        for (std::uint32_t i = 0; i < r.crossings.size(); ++i)
            if (r.crossings[i].edge == edge) return i;
        return std::uint32_t{0};
    };
    r.spans.push_back({x0, x1, index_of(left.edge), index_of(right.edge)});
}

void StepsRecorder::push(std::uint32_t pixel) {
    ++stack_size_;
    if (fills_.empty() || !count()) return;
    auto& steps = fills_.back().steps;
    if (steps.empty()) steps.push_back(Step{});  // the seed's push: a step without a pop
    steps.back().pushes.push_back(pixel);
    steps.back().stack_size = stack_size_;
}

void StepsRecorder::pop(std::uint32_t pixel) {
    --stack_size_;
    if (fills_.empty() || !count()) return;
    Step s;
    s.pop = pixel;
    s.stack_size = stack_size_;
    fills_.back().steps.push_back(std::move(s));
}

void StepsRecorder::repaint(std::uint32_t first, std::uint32_t end) {
    if (fills_.empty() || fills_.back().steps.empty() || overflowed()) return;
    Step& s = fills_.back().steps.back();
    s.repaint_first = first;
    s.repaint_end = end;
}

json StepsRecorder::document(json stats) const {
    const bool image = scene_.image.has_value();
    const int w = image ? scene_.image->width : scene_.width;
    const int h = image ? scene_.image->height : scene_.height;
    const auto uw = static_cast<std::uint32_t>(w);
    auto xy = [uw](std::uint32_t p) { return json::array({p % uw, p / uw}); };
    const bool parity = scene_.algorithm == core::FillAlgorithm::kParity && !image;

    json doc = {{"algorithm", parity ? "parity" : "seed"},
                {"width", w},
                {"height", h},
                {"events", events_},
                {"stats", std::move(stats)}};
    if (!parity) {
        doc["seed_method"] =
            scene_.seed_options.method == core::SeedFillMethod::kSpan ? "span" : "stack";
        doc["connectivity"] = static_cast<int>(scene_.seed_options.connectivity);
        doc["region"] = scene_.region == core::FillRegion::kBoundary ? "boundary" : "interior";
    }
    json fills = json::array();
    for (const Fill& f : fills_) {
        json jf = json::object();
        jf[image ? "seed_index" : "shape"] = f.index;
        if (parity) {
            json edges = json::array();
            std::uint32_t id = 0;
            const auto& contours = scene_.shapes[f.index].contours;
            for (std::size_t c = 0; c < contours.size(); ++c) {
                const auto& v = contours[c];
                for (std::size_t k = 0; k < v.size(); ++k, ++id) {
                    const auto& a = v[k];
                    const auto& b = v[(k + 1) % v.size()];
                    edges.push_back({{"edge", id},
                                     {"contour", c},
                                     {"from", {a.x, a.y}},
                                     {"to", {b.x, b.y}}});
                }
            }
            json rows = json::array();
            for (const Row& r : f.rows) {
                json cs = json::array();
                for (std::size_t i = 0; i < r.crossings.size(); ++i)
                    cs.push_back({{"x", r.crossings[i].x},
                                  {"edge", r.crossings[i].edge},
                                  {"count", i + 1}});
                json ss = json::array();
                for (const Span& s : r.spans)
                    ss.push_back({{"x0", s.x0}, {"x1", s.x1}, {"left", s.left}, {"right", s.right}});
                rows.push_back({{"y", r.y},
                                {"scanline", r.y + 0.5},
                                {"crossings", std::move(cs)},
                                {"spans", std::move(ss)}});
            }
            jf["edges"] = std::move(edges);
            jf["rows"] = std::move(rows);
        } else {
            jf["seed"] = f.seed ? json::array({f.seed->x, f.seed->y}) : json(nullptr);
            json steps = json::array();
            for (const Step& s : f.steps) {
                json pushes = json::array();
                for (const std::uint32_t p : s.pushes) pushes.push_back(xy(p));
                json js = {{"pop", s.pop < 0 ? json(nullptr)
                                             : xy(static_cast<std::uint32_t>(s.pop))},
                           {"push", std::move(pushes)},
                           {"stack_size", s.stack_size}};
                if (s.pop >= 0) {
                    if (s.repaint_first < 0) {
                        js["repaint"] = nullptr;
                    } else {
                        const auto first = static_cast<std::uint32_t>(s.repaint_first);
                        const auto end = static_cast<std::uint32_t>(s.repaint_end);
                        js["repaint"] = {{"y", first / uw},
                                         {"x0", first % uw},
                                         {"x1", first % uw + (end - first)}};
                    }
                }
                steps.push_back(std::move(js));
            }
            jf["steps"] = std::move(steps);
        }
        fills.push_back(std::move(jf));
    }
    doc["fills"] = std::move(fills);
    return doc;
}

}  // namespace shadelab::api
