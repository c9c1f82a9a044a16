// WritePng (declared in render.h): libpng with its setjmp error path kept to
// this one function.
#include <csetjmp>
#include <cstdio>
#include <stdexcept>

#include <png.h>

#include "sim/render.h"

namespace rockex::sim {
namespace {

// Runs the libpng calls; returns nullptr on success or libpng's message.
const char* WriteRows(std::FILE* file, const Image& image) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return "png_create_write_struct failed";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return "png_create_info_struct failed";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return "libpng error while writing";
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int row = 0; row < image.height; ++row) {
    png_write_row(png, &image.rgb[static_cast<std::size_t>(row) * image.width * 3]);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return nullptr;
}

}  // namespace

void WritePng(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw std::invalid_argument("WritePng: image size does not match its pixels");
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw std::runtime_error("WritePng: cannot open '" + path + "' for writing");
  const char* error = WriteRows(file, image);
  const bool closed = std::fclose(file) == 0;
  if (error) throw std::runtime_error(std::string("WritePng: ") + error + " ('" + path + "')");
  if (!closed) throw std::runtime_error("WritePng: cannot close '" + path + "'");
}

}  // namespace rockex::sim
