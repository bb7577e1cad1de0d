#include "common/image/png_write.h"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace vrc {

namespace {

struct PngError {
  char text[256] = "";
};

void on_error(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->text, sizeof e->text, "%s", msg);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// libpng reports errors by longjmp: only trivially destructible locals
// between the setjmp and the calls that may jump.
bool encode(std::FILE* file, int width, int height, int color_type, const std::uint8_t* rows, std::size_t stride,
            const png_color* palette, int palette_size, PngError* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  // An orbit writes three PNGs a frame on the cores that render it. zlib's
  // fastest level with the Up filter alone wrote a 512x512 CT frame in a
  // third of the time of the defaults (level 6, every filter tried per row),
  // for a file 11% larger. Run-length matches only (Z_RLE) were faster still
  // and smaller for all three images (frame 2.7 ms and 90 KB against 2.9 ms
  // and 93 KB; ownership 1.1 KB against 2.4 KB). The pixels are the same.
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  if (palette) png_set_PLTE(png, info, palette, palette_size);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rows + static_cast<std::size_t>(y) * stride);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void write_file(const std::string& path, int width, int height, int color_type, const std::uint8_t* rows,
                std::size_t stride, const png_color* palette = nullptr, int palette_size = 0) {
  if (width < 1 || height < 1) throw std::runtime_error(path + ": cannot write an empty image");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  PngError err;
  if (!encode(file.get(), width, height, color_type, rows, stride, palette, palette_size, &err))
    throw std::runtime_error(path + ": cannot write the PNG: " + (err.text[0] ? err.text : "out of memory"));
  if (std::fflush(file.get()) != 0 || std::ferror(file.get()))
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  if (std::fclose(file.release()) != 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
}

}  // namespace

void write_png(const std::string& path, int width, int height, int channels, const std::uint8_t* pixels) {
  if (channels != 1 && channels != 3 && channels != 4)
    throw std::runtime_error(path + ": PNGs are written as grey, RGB or RGBA");
  const int type = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA;
  write_file(path, width, height, type, pixels, static_cast<std::size_t>(width) * channels);
}

void write_png_palette(const std::string& path, int width, int height, const std::uint8_t* indices,
                       const std::vector<std::array<std::uint8_t, 3>>& palette) {
  if (palette.empty() || palette.size() > 256) throw std::runtime_error(path + ": a palette holds 1 to 256 colours");
  png_color colors[256];
  for (std::size_t i = 0; i < palette.size(); ++i) colors[i] = {palette[i][0], palette[i][1], palette[i][2]};
  write_file(path, width, height, PNG_COLOR_TYPE_PALETTE, indices, static_cast<std::size_t>(width), colors,
             static_cast<int>(palette.size()));
}

}  // namespace vrc
