// The list of canvas back-ends: add a new one here (see docs/RENDERING.md).
#include "render/cairo_canvas.h"
#include "render/canvas.h"
#include "render/osmesa_canvas.h"

namespace amm {

std::unique_ptr<Canvas> make_canvas(const CanvasDef& def) {
  if (def.backend == "osmesa") return make_osmesa_canvas(def);
  if (def.backend == "cairo") return make_cairo_canvas(def);
  throw RenderError("unknown canvas back-end '" + def.backend + "' (known: osmesa, cairo)");
}

std::string canvas_backend_for(FigureFormat format) { return format == FigureFormat::png ? "osmesa" : "cairo"; }

}  // namespace amm
