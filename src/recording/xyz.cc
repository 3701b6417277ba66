// Plain "x y z" text clouds, and reading cloud files by extension.
#include <algorithm>
#include <cctype>
#include <fstream>

#include "burrow/io/npy.h"
#include "burrow/recording/cloud_files.h"
#include "burrow/recording/text_scan.h"

namespace burrow::recording {

sensor::PointCloud parse_xyz(std::span<const std::uint8_t> bytes, const std::string& name) {
  sensor::PointCloud cloud;
  // A point line holds at least "0 0 0\n": reserving for that many is bounded by the file.
  cloud.points.reserve(bytes.size() / 6);
  detail::LineReader lines(detail::as_text(bytes));
  std::vector<std::string_view> w;
  while (const auto line = lines.next()) {
    detail::split_words(*line, w);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string where = name + ": line " + std::to_string(lines.line_number()) + ": ";
    if (w.size() != 3) {
      throw io::FormatError(where + std::to_string(w.size()) +
                            " values, expected 3 (x y z, metres)");
    }
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) {
      const auto v = detail::parse_number<float>(w[static_cast<std::size_t>(a)]);
      if (!v) {
        throw io::FormatError(where + "'" + std::string(w[static_cast<std::size_t>(a)]) +
                              "' is not a number");
      }
      p[a] = *v;
    }
    cloud.points.push_back(p);
  }
  cloud.points.shrink_to_fit();
  return cloud;
}

std::optional<CloudFormat> cloud_format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  if (ext == ".xyz" || ext == ".txt" || ext == ".dat") return CloudFormat::kXyz;
  return std::nullopt;
}

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw io::FormatError(path.string() + ": is a directory, not a file");
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw io::FormatError(path.string() + ": cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) throw io::FormatError(path.string() + ": cannot tell its size");
  in.seekg(0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw io::FormatError(path.string() + ": read error");
  }
  return bytes;
}

sensor::PointCloud read_cloud_file(const std::filesystem::path& path) {
  const auto format = cloud_format_of(path);
  if (!format) {
    throw io::FormatError(path.string() +
                          ": unknown cloud file extension (expected .pcd, .ply, .xyz, .txt or "
                          ".dat)");
  }
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  switch (*format) {
    case CloudFormat::kPcd:
      return parse_pcd(bytes, path.string());
    case CloudFormat::kPly:
      return parse_ply(bytes, path.string());
    case CloudFormat::kXyz:
      return parse_xyz(bytes, path.string());
  }
  return {};
}

}  // namespace burrow::recording
