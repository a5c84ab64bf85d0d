// The OSMesa back-end of Canvas: software OpenGL (llvmpipe) into a buffer in memory.
//
// Promise: needs no display, no X server and no GPU. Each canvas owns one OSMesa context
// (legacy compatibility profile, fixed-function pipeline) and, when multisampling is
// asked for and supported, a multisampled framebuffer object that is resolved before
// read-back. Context creation, any GL error and an incomplete framebuffer are reported
// as amm::RenderError naming the failing call (an unavailable multisample buffer is not
// an error: the canvas draws without it and samples() says 0). Contexts may be created
// and destroyed one after another or held several at once; see canvas.h for threads.
// GL and OSMesa headers stay out of this header.
#pragma once

#include <memory>

#include "render/canvas.h"

namespace amm {

std::unique_ptr<Canvas> make_osmesa_canvas(const CanvasDef& def);

}  // namespace amm
