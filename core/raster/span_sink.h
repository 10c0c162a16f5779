#pragma once
/// \file
/// Scan converters emit horizontal spans to a sink (Skia's blitter idea): the fill decides *which*
/// pixels, the sink decides *what* happens to them (paint a colour, interpolate attributes, record
/// for a test).

namespace shadelab::core {

/// Receives half-open spans [x0, x1) on row y, already clipped to the canvas, x0 < x1.
/// Rows arrive in increasing y; spans within a row in increasing x and never overlapping.
class SpanSink {
  public:
    virtual ~SpanSink() = default;
    virtual void span(int y, int x0, int x1) = 0;
};

}  // namespace shadelab::core
