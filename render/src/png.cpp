// PNG output through libpng's simplified API (no setjmp/longjmp here): the
// image is encoded in memory, then written atomically.

#include <png.h>

#include <ostream>

#include "featline/io.h"
#include "featline/render.h"

namespace featline {

void write_png(const std::string& path, const Image& image) {
  FEATLINE_CHECK(image.width > 0 && image.height > 0, "write_png: the image is empty");
  FEATLINE_CHECK(image.rgb.size() == 3 * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height),
                 "write_png: rgb must hold 3 * width * height bytes");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> bytes(PNG_IMAGE_PNG_SIZE_MAX(png));
  png_alloc_size_t size = bytes.size();
  const int ok = png_image_write_to_memory(&png, bytes.data(), &size, 0, image.rgb.data(),
                                           static_cast<png_int_32>(3 * image.width), nullptr);
  const std::string message = png.message;
  png_image_free(&png);
  if (!ok) throw IoError(path + ": cannot write: PNG encoding failed: " + message);
  write_file_atomically(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
  });
}

}  // namespace featline
