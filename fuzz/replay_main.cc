// Replays inputs through a fuzz target without libFuzzer, so the regression inputs
// (fuzz/regressions/<target>/) and the seeds (fuzz/corpus/<target>/) run as ordinary tests, in
// every build (release, and under ASan + UBSan in the asan build).
//   <target>_replay DIR_OR_FILE...     exit 0 when every input ran through

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int replay(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
  std::printf("replay: %s (%zu bytes)\n", file.c_str(), bytes.size());
  std::fflush(stdout);
  return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t inputs = 0;
  for (int k = 1; k < argc; ++k) {
    const std::filesystem::path p = argv[k];
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        if (e.is_regular_file()) {
          replay(e.path());
          ++inputs;
        }
      }
    } else if (std::filesystem::is_regular_file(p)) {
      replay(p);
      ++inputs;
    }
  }
  std::printf("replay: %zu inputs ran through\n", inputs);
  return inputs > 0 ? 0 : 1;
}
