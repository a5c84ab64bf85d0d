// The cairo back-end of Canvas: vector output (SVG, PDF) of the same drawing calls the
// OSMesa back-end rasterizes.
//
// Promise: needs no display. Shapes are recorded (a cairo recording surface) as paths:
// discs and rings as circular arcs, lines and markers as strokes (butt ends, round
// joins), polygons as filled paths, and each batch of triangles of one colour as one
// filled path (their union, so a band or a rectangle has no seams where its triangles
// meet). The queued text is set in DejaVu Sans (fontconfig's "sans-serif" when DejaVu is
// missing) with the cap height TextStyle asks for, and text_size() measures that font.
// encode() replays the recording onto an SVG or a PDF surface (one page; 1 px of the
// canvas is 1 pt of the page) or onto an image for PNG; read_pixels() and render() give
// the same picture as a raster (cairo's own anti-aliasing), so it can be compared with
// the OSMesa one. The files carry no date: the same drawing calls in the same order give
// the same bytes (SVG element ids count the cairo surfaces of the process, so they
// follow the calls). Cairo errors are amm::RenderError naming the call. Cairo headers stay
// out of this header.
#pragma once

#include <memory>

#include "render/canvas.h"

namespace amm {

std::unique_ptr<Canvas> make_cairo_canvas(const CanvasDef& def);

}  // namespace amm
