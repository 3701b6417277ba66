// Fuzz target: the mesh loader (sim::load_mesh, over assimp). The first input byte picks the
// file extension (assimp chooses its parser by extension and content), the rest is the file.
// An accepted mesh must have triangles whose vertex indices are in range.

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "burrow/sim/mesh_loader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace burrow;
  if (size < 1) return 0;
  static const char* const kExtensions[] = {"obj", "stl", "ply", "dae"};
  const std::string name = std::string("mesh.") + kExtensions[data[0] % 4];
  const std::filesystem::path path = fuzz::write_input(name.c_str(), data + 1, size - 1);
  try {
    // One reader for the whole run, as a user loading several files would: a new importer per
    // input cost 0.1 s of the fuzzer's time (10 inputs a second).
    static sim::MeshReader reader;
    const sim::TriangleMesh mesh = reader.read(path.string());
    const auto n = static_cast<int>(mesh.vertices.size());
    for (const auto& t : mesh.triangles) {
      if (t.minCoeff() < 0 || t.maxCoeff() >= n) std::abort();
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
