#include "render/figure_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include "core/atomic_file.h"

namespace amm {

namespace {

std::optional<FigureFormat> parse(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "png") return FigureFormat::png;
  if (s == "svg") return FigureFormat::svg;
  if (s == "pdf") return FigureFormat::pdf;
  return std::nullopt;
}

}  // namespace

const char* figure_format_name(FigureFormat format) {
  switch (format) {
    case FigureFormat::svg: return "svg";
    case FigureFormat::pdf: return "pdf";
    case FigureFormat::png:
    default: return "png";
  }
}

FigureFormat figure_format(const std::string& path, const std::string& format) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  const std::optional<FigureFormat> by_ext = parse(ext);
  if (!format.empty()) {
    const bool lower =
        std::none_of(format.begin(), format.end(), [](char c) { return std::isupper(static_cast<unsigned char>(c)); });
    const std::optional<FigureFormat> f = lower ? parse(format) : std::nullopt;
    if (!f) throw FigureFormatError("--format " + format + ": expected png, svg or pdf");
    if (by_ext && *by_ext != *f)
      throw FigureFormatError("--format " + format + " contradicts the file name " + path + " (." + ext +
                              "); give a matching extension, or leave one of the two out");
    return *f;
  }
  if (!by_ext)
    throw FigureFormatError("figure " + path + ": the extension chooses the format (.png, .svg or .pdf); " +
                            "give one, or --format png|svg|pdf");
  return *by_ext;
}

std::unique_ptr<Canvas> make_figure_canvas(FigureFormat format, CanvasDef def) {
  def.backend = canvas_backend_for(format);
  return make_canvas(def);
}

void write_figure(Canvas& canvas, FigureFormat format, const std::string& path) {
  write_file_atomic(path, canvas.encode(format));
}

}  // namespace amm
