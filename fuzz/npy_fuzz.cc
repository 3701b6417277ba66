// Fuzz target: the .npy reader (io::read_npy, io::read_npy_grid). An accepted array must hold
// exactly shape-product elements of its dtype, and every element must be readable.

#include <cstdlib>

#include "burrow/io/npy.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace burrow;
  const std::filesystem::path path = fuzz::write_input("npy", data, size);
  try {
    const io::NpyArray a = io::read_npy(path);
    if (a.data.size() != a.size() * io::dtype_size(a.dtype)) std::abort();
    double sum = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += a.at(k);
    (void)sum;
  } catch (const io::FormatError&) {
  }
  try {
    const io::Grid2D g = io::read_npy_grid(path);
    if (g.values.size() != g.rows * g.cols) std::abort();
  } catch (const io::FormatError&) {
  }
  return 0;
}
