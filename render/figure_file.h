// Figure files: which format a file gets and writing a canvas's picture in it.
//
// Promise: figure_format(path, format) follows one rule. A given `format` ("png", "svg"
// or "pdf", lower case) decides, and the path's extension must then be that format's or
// none of the three (".png", ".svg", ".pdf", any case); without `format` the extension
// decides. Anything else (an unknown format, a format that contradicts the extension, no
// format and no known extension) is a FigureFormatError (an InputError: exit 2) that says
// what was given. write_figure() encodes the canvas's picture in the format and writes it
// through write_file_atomic() (no partial file under the final name); a canvas that
// cannot write the format (osmesa: PNG only) is a RenderError.
#pragma once

#include <string>

#include "core/error.h"
#include "render/canvas.h"

namespace amm {

struct FigureFormatError : InputError {
  using InputError::InputError;
};

FigureFormat figure_format(const std::string& path, const std::string& format = "");
const char* figure_format_name(FigureFormat format);  // "png", "svg", "pdf"

// A canvas of the back-end for `format` (canvas_backend_for) and `def`'s other fields.
std::unique_ptr<Canvas> make_figure_canvas(FigureFormat format, CanvasDef def = {});

void write_figure(Canvas& canvas, FigureFormat format, const std::string& path);

}  // namespace amm
