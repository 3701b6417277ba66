// Fuzz target: the PNG readers (io::read_png_rgb, io::read_png_gray16, over libpng). An accepted
// image must hold exactly width * height pixels.

#include <cstdlib>

#include "burrow/io/npy.h"  // FormatError
#include "burrow/io/png_image.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace burrow;
  const std::filesystem::path path = fuzz::write_input("png", data, size);
  try {
    const io::RgbImage rgb = io::read_png_rgb(path);
    if (rgb.pixels().size() !=
        static_cast<std::size_t>(rgb.width()) * static_cast<std::size_t>(rgb.height()) * 3) {
      std::abort();
    }
  } catch (const io::FormatError&) {
  }
  try {
    const io::Gray16Image g = io::read_png_gray16(path);
    if (g.data.size() != static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height)) {
      std::abort();
    }
  } catch (const io::FormatError&) {
  }
  return 0;
}
