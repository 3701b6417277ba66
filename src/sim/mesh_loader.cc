#include "burrow/sim/mesh_loader.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "burrow/io/ply_header.h"

namespace burrow::sim {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("cannot load mesh '" + path + "': " + why);
}

// PLY files are checked by burrow before assimp reads them, because Debian's assimp 5.2 does not
// survive bad ones (all found by fuzzing):
//  - a header states how many of each element follow (`element vertex N`), and assimp reserves
//    and loops over that many before it looks at the data: a 200-byte file claiming 200 million
//    vertices took 2.4 GB and 12 s (binary) or over a minute (ASCII). So the counts are checked
//    against the bytes after the header: each instance needs at least, in a binary file, the
//    sizes of its scalar properties and of its lists' count fields; in an ASCII file, one
//    character and one separator per property (and any instance one byte);
//  - without an `end_header` line, or with a header line it does not know, it read past the
//    end of the file for ever; so the header must follow the format's grammar
//    (io::parse_ply_header), without blank lines, which the grammar skips but assimp may not;
//  - an ASCII body with control bytes in it (a NUL) hung it too; an ASCII body may only hold
//    printable characters and white space.
void check_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // assimp says why
  // assimp reads a file as PLY by its extension, or by a "ply" of any case at its start.
  std::string magic(3, '\0');
  in.read(magic.data(), 3);
  magic.resize(static_cast<std::size_t>(in.gcount()));
  std::string extension = std::filesystem::path(path).extension().string();
  for (std::string* t : {&magic, &extension}) {
    for (char& ch : *t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  if (magic != "ply" && extension != ".ply") return;
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  // Only a PLY file reads on: the header, up to the grammar's limit and one byte past it (no
  // more than the file holds, when its size is known).
  std::uintmax_t head_bytes = io::kMaxPlyHeaderBytes + 1;
  if (!ec) head_bytes = std::min(head_bytes, file_size);
  in.clear();
  in.seekg(0);
  std::string head(static_cast<std::size_t>(head_bytes), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  io::PlyHeader header;
  try {
    header = io::parse_ply_header(head);
  } catch (const io::PlyHeaderError& e) {
    fail(path, std::string("bad PLY header: ") + e.what());
  }
  if (header.blank_lines > 0) fail(path, "bad PLY header: it has blank lines");
  if (ec || file_size < header.data_offset) return;
  const std::uint64_t data_bytes = file_size - header.data_offset;
  const bool ascii = header.format == io::PlyFormat::kAscii;

  std::uint64_t need = 0;
  for (const io::PlyElement& e : header.elements) {
    const std::uint64_t per = std::max<std::uint64_t>(
        1, ascii ? 2 * static_cast<std::uint64_t>(e.properties.size()) : e.least_binary_bytes());
    // count <= data_bytes first, so the product below stays far from overflowing.
    const bool too_many = e.count > data_bytes + 1 || e.count * per > data_bytes + 1 ||
                          need + e.count * per > data_bytes + 1;
    if (too_many) {
      fail(path, "its PLY header claims " + std::to_string(e.count) + " " + e.name +
                     " elements, which need at least " + std::to_string(e.count * per) +
                     " bytes, but only " + std::to_string(data_bytes) +
                     " bytes follow the header (truncated or corrupted)");
    }
    need += e.count * per;
  }
  if (ascii) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(header.data_offset));
    char buffer[1 << 16];
    std::uint64_t offset = header.data_offset;
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
      const auto got = static_cast<std::size_t>(in.gcount());
      for (std::size_t k = 0; k < got; ++k) {
        const auto ch = static_cast<unsigned char>(buffer[k]);
        if (ch < 0x20 && ch != '\n' && ch != '\r' && ch != '\t' && ch != '\v' && ch != '\f') {
          fail(path, "its ASCII PLY data has the control byte " + std::to_string(ch) +
                         " at offset " + std::to_string(offset + k));
        }
      }
      offset += got;
    }
  }
}

// Every face of every mesh has at least one index, each below the mesh's vertex count, and each
// mesh's primitive types are set from its faces (what assimp's post-processing assumes).
void check_faces(const std::string& path, aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    aiMesh* mesh = scene.mMeshes[m];
    if (mesh == nullptr) fail(path, "mesh " + std::to_string(m) + " is missing");
    unsigned types = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 0 || face.mIndices == nullptr) {
        fail(path, "mesh " + std::to_string(m) + " face " + std::to_string(f) + " has no vertices");
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) {
          fail(path, "mesh " + std::to_string(m) + " face " + std::to_string(f) +
                         " refers to vertex " + std::to_string(face.mIndices[k]) + " of " +
                         std::to_string(mesh->mNumVertices));
        }
      }
      types |= face.mNumIndices == 1   ? aiPrimitiveType_POINT
               : face.mNumIndices == 2 ? aiPrimitiveType_LINE
               : face.mNumIndices == 3 ? aiPrimitiveType_TRIANGLE
                                       : aiPrimitiveType_POLYGON;
    }
    mesh->mPrimitiveTypes = types;
  }
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

struct Collector {
  const aiScene* scene;
  double min_area;
  TriangleMesh mesh;
  std::size_t read = 0;
  std::size_t dropped = 0;

  // Depth-first over the node tree, accumulating transforms (parent * child: assimp's matrices
  // act on column vectors). The root's matrix carries COLLADA's <unit>.
  void walk(const aiNode* node, const Eigen::Matrix4d& parent) {
    const Eigen::Matrix4d m = parent * to_eigen(node->mTransformation);
    const Eigen::Matrix3d linear = m.topLeftCorner<3, 3>();
    const bool mirrored = linear.determinant() < 0.0;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      add(scene->mMeshes[node->mMeshes[k]], m, mirrored);
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) walk(node->mChildren[c], m);
  }

  void add(const aiMesh* am, const Eigen::Matrix4d& m, bool mirrored) {
    // Transform in double: the Edgar section's matrices translate by tens of thousands of
    // centimetres before the unit scales them down.
    std::vector<Eigen::Vector3d> world(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      world[v] = (m * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>();
    }
    // Vertices are added on first use, so unused ones (lines, points, dropped triangles) stay
    // out.
    std::vector<std::int32_t> remap(am->mNumVertices, -1);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      ++read;
      std::array<unsigned, 3> idx{face.mIndices[0], face.mIndices[1], face.mIndices[2]};
      if (idx[0] >= am->mNumVertices || idx[1] >= am->mNumVertices || idx[2] >= am->mNumVertices) {
        ++dropped;
        continue;
      }
      if (mirrored) std::swap(idx[1], idx[2]);  // keep the winding the file meant
      const Eigen::Vector3d& a = world[idx[0]];
      const Eigen::Vector3d& b = world[idx[1]];
      const Eigen::Vector3d& c = world[idx[2]];
      const double area = 0.5 * (b - a).cross(c - a).norm();
      if (!(area > min_area)) {
        ++dropped;
        continue;
      }
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        std::int32_t& r = remap[idx[k]];
        if (r < 0) {
          r = static_cast<std::int32_t>(mesh.vertices.size());
          mesh.vertices.push_back(world[idx[k]].cast<float>());
        }
        tri[k] = r;
      }
      // Rounding to float can still collapse a sliver.
      const Eigen::Vector3f& fa = mesh.vertices[tri[0]];
      const Eigen::Vector3f& fb = mesh.vertices[tri[1]];
      const Eigen::Vector3f& fc = mesh.vertices[tri[2]];
      if (!((fb - fa).cross(fc - fa).squaredNorm() > 0.0f)) {
        ++dropped;
        continue;
      }
      mesh.triangles.push_back(tri);
    }
  }
};

// The proper rotation taking `up` to +z (x, y follow so that the frame stays right-handed).
Eigen::Matrix3f rotation_to_z(UpAxis up) {
  Eigen::Matrix3f r;
  switch (up) {
    case UpAxis::kPlusX:  // (x, y, z) -> (-z, y, x)
      r << 0, 0, -1, 0, 1, 0, 1, 0, 0;
      break;
    case UpAxis::kMinusX:  // (x, y, z) -> (z, y, -x)
      r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
      break;
    case UpAxis::kPlusY:  // (x, y, z) -> (x, -z, y)
      r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      break;
    case UpAxis::kMinusY:  // (x, y, z) -> (x, z, -y)
      r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
      break;
    case UpAxis::kMinusZ:  // (x, y, z) -> (x, -y, -z)
      r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      break;
    case UpAxis::kPlusZ:
    case UpAxis::kAuto:
      r.setIdentity();
      break;
  }
  return r;
}

UpAxis axis_of(int axis, bool plus) {
  static constexpr std::array<UpAxis, 6> kAxes{UpAxis::kPlusX,  UpAxis::kMinusX, UpAxis::kPlusY,
                                               UpAxis::kMinusY, UpAxis::kPlusZ,  UpAxis::kMinusZ};
  return kAxes[static_cast<std::size_t>(2 * axis + (plus ? 0 : 1))];
}

}  // namespace

std::optional<UpAxis> parse_up_axis(std::string_view text) {
  if (text == "auto") return UpAxis::kAuto;
  if (text == "+x" || text == "x") return UpAxis::kPlusX;
  if (text == "-x") return UpAxis::kMinusX;
  if (text == "+y" || text == "y") return UpAxis::kPlusY;
  if (text == "-y") return UpAxis::kMinusY;
  if (text == "+z" || text == "z") return UpAxis::kPlusZ;
  if (text == "-z") return UpAxis::kMinusZ;
  return std::nullopt;
}

std::string to_string(UpAxis axis) {
  switch (axis) {
    case UpAxis::kAuto:
      return "auto";
    case UpAxis::kPlusX:
      return "+x";
    case UpAxis::kMinusX:
      return "-x";
    case UpAxis::kPlusY:
      return "+y";
    case UpAxis::kMinusY:
      return "-y";
    case UpAxis::kPlusZ:
      return "+z";
    case UpAxis::kMinusZ:
      return "-z";
  }
  return "?";
}

UpAxis detect_up_axis(const TriangleMesh& mesh) {
  if (mesh.vertices.empty() || mesh.triangles.empty()) return UpAxis::kPlusZ;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  const Eigen::Vector3d extent = hi - lo;
  int axis = 2;  // ties go to z, then y
  if (extent.y() < extent[axis]) axis = 1;
  if (extent.x() < extent[axis]) axis = 0;
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  const double height = extent[axis];
  if (!(height > 0.0)) return axis_of(axis, true);

  // Local comparison, so that a mine whose floor climbs more than its height over its length
  // is still judged right: the mesh is sampled (points on a regular barycentric grid of each
  // triangle, about `step` apart) into square bins across the axis; within each bin, nearly
  // flat area below the bin's mid height votes for +, above it for -.
  const double span = std::max(extent[u], extent[v]);
  const double bin = std::max({2.0 * height, span / 512.0, 1e-9});
  double step = std::max(bin / 4.0, span / 4096.0);
  auto samples_of = [&](const Eigen::Vector3i& t) {
    const Eigen::Vector3f& a = mesh.vertices[t[0]];
    const Eigen::Vector3f& b = mesh.vertices[t[1]];
    const Eigen::Vector3f& c = mesh.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    return std::clamp(static_cast<int>(std::ceil(longest / step)), 1, 256);
  };
  {
    // At most about kBudget sample points over the whole mesh (many long slivers would
    // otherwise cost k^2 each).
    constexpr double kBudget = 4e6;
    double total = 0.0;
    for (const Eigen::Vector3i& t : mesh.triangles) total += std::pow(samples_of(t), 2.0);
    if (total > kBudget) step *= std::sqrt(total / kBudget);
  }
  const auto nu = static_cast<std::int64_t>(extent[u] / bin) + 1;
  const auto nv = static_cast<std::int64_t>(extent[v] / bin) + 1;
  struct Bin {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
  };
  std::vector<Bin> bins(static_cast<std::size_t>(nu * nv));
  struct FlatSample {
    std::size_t bin;
    double h;
    double area;
  };
  std::vector<FlatSample> flat;
  const double cos_flat = std::cos(14.0 * M_PI / 180.0);
  auto bin_of = [&](const Eigen::Vector3d& p) {
    const auto i =
        std::clamp<std::int64_t>(static_cast<std::int64_t>((p[u] - lo[u]) / bin), 0, nu - 1);
    const auto j =
        std::clamp<std::int64_t>(static_cast<std::int64_t>((p[v] - lo[v]) / bin), 0, nv - 1);
    return static_cast<std::size_t>(i * nv + j);
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d e1 = mesh.vertices[t[1]].cast<double>() - a;
    const Eigen::Vector3d e2 = mesh.vertices[t[2]].cast<double>() - a;
    const Eigen::Vector3d n = e1.cross(e2);
    const double area = 0.5 * n.norm();
    if (!(area > 0.0)) continue;
    const bool is_flat = std::abs(n[axis]) >= cos_flat * 2.0 * area;
    const int k = samples_of(t);
    const double w = area / (static_cast<double>(k) * k);
    // The k^2 sub-triangles' centroids: k (k + 1) / 2 upright, k (k - 1) / 2 inverted.
    auto sample = [&](double s, double r) {
      const Eigen::Vector3d p = a + s * e1 + r * e2;
      Bin& b = bins[bin_of(p)];
      b.lo = std::min(b.lo, p[axis]);
      b.hi = std::max(b.hi, p[axis]);
      if (is_flat) flat.push_back({bin_of(p), p[axis], w});
    };
    for (int i = 0; i < k; ++i) {
      for (int j = 0; i + j < k; ++j) {
        sample((i + 1.0 / 3.0) / k, (j + 1.0 / 3.0) / k);
        if (i + j < k - 1) sample((i + 2.0 / 3.0) / k, (j + 2.0 / 3.0) / k);
      }
    }
  }
  double low = 0.0;
  double high = 0.0;
  for (const FlatSample& s : flat) {
    const Bin& b = bins[s.bin];
    // A bin holding one level only (a floor with nothing above, a double-sided sheet) says
    // nothing about the sign.
    if (!(b.hi - b.lo > 0.25 * height)) continue;
    const double mid = 0.5 * (b.lo + b.hi);
    if (s.h < mid) {
      low += s.area;
    } else if (s.h > mid) {
      high += s.area;
    }
  }
  if (low > 1.02 * high) return axis_of(axis, true);
  if (high > 1.02 * low) return axis_of(axis, false);
  // Tie: the floor of a model usually sits near height 0.
  const double below = std::abs(0.0 - lo[axis]);
  const double above = std::abs(hi[axis] - 0.0);
  return axis_of(axis, !(above < below));
}

UpAxis orient_up(TriangleMesh& mesh, UpAxis up) {
  if (up == UpAxis::kAuto) up = detect_up_axis(mesh);
  if (up != UpAxis::kPlusZ) {
    const Eigen::Matrix3f r = rotation_to_z(up);
    for (Eigen::Vector3f& p : mesh.vertices) p = r * p;
  }
  return up;
}

MeshReader::MeshReader() : importer_(std::make_unique<Assimp::Importer>()) {
  // Headers lie about the up axis (see data/worlds/README.md): keep the file's axes as they
  // are and choose up ourselves.
  importer_->SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer_->SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
}

MeshReader::~MeshReader() = default;
MeshReader::MeshReader(MeshReader&&) noexcept = default;
MeshReader& MeshReader::operator=(MeshReader&&) noexcept = default;

TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& options,
                       MeshLoadReport* report) {
  return MeshReader().read(path, options, report);
}

TriangleMesh MeshReader::read(const std::string& path, const MeshLoadOptions& options,
                              MeshLoadReport* report) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) fail(path, "it is a directory");
  check_ply(path);
  Assimp::Importer& importer = *importer_;
  // The scene is the importer's until the next file: free it however this one ends.
  struct FreeScene {
    Assimp::Importer& importer;
    ~FreeScene() { importer.FreeScene(); }
  } free_scene{importer};
  // Read first, check, then post-process: Debian's assimp asserts (abort()) in its triangulation
  // when a reader's faces disagree with the primitive types it declared for the mesh (a PLY
  // whose vertex lines have more values than properties, found by fuzzing).
  const aiScene* raw = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (!raw || !raw->mRootNode) {
    fail(path, std::string("unreadable (") + importer.GetErrorString() + ")");
  }
  check_faces(path, *const_cast<aiScene*>(raw));  // the importer owns it; post-processing edits it
  const aiScene* scene = importer.ApplyPostProcessing(
      aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) {
    fail(path, std::string("unreadable (") + importer.GetErrorString() + ")");
  }
  Collector collector{scene, options.min_triangle_area_m2, {}, 0, 0};
  collector.walk(scene->mRootNode, Eigen::Matrix4d::Identity());
  if (collector.mesh.triangles.empty()) fail(path, "it has no triangles");
  TriangleMesh mesh = std::move(collector.mesh);
  const UpAxis used = orient_up(mesh, options.up);
  if (report) {
    report->up = used;
    report->triangles_read = collector.read;
    report->degenerate_dropped = collector.dropped;
    const Eigen::Matrix3d root = to_eigen(scene->mRootNode->mTransformation).topLeftCorner<3, 3>();
    report->unit_scale = std::cbrt(std::abs(root.determinant()));
  }
  return mesh;
}

namespace {

struct StartCandidate {
  double z = 0.0;
  double yaw = 0.0;
};

class StartProbe {
 public:
  StartProbe(const World& world, const StartSearchOptions& o, bool strict)
      : world_(world), o_(o), strict_(strict), cos_tilt_(std::cos(o.max_tilt_deg * M_PI / 180.0)) {}

  std::optional<StartCandidate> evaluate(double x, double y) const {
    const auto z = column_floor(x, y);
    if (!z) return std::nullopt;
    if (!room_around(x, y, *z)) return std::nullopt;
    const Eigen::Vector3d eye(x, y, *z + kEye);
    int enclosed = 0;
    double best_free = -1.0;
    double best_yaw = 0.0;
    for (int k = 0; k < kHeadings; ++k) {
      const double yaw = 2.0 * M_PI * k / kHeadings;
      const auto hit = world_.raycast(eye, {std::cos(yaw), std::sin(yaw), 0.0}, kFar);
      const double free = hit ? hit->distance : kFar;
      if (hit) ++enclosed;
      if (free > best_free + 1e-9) {
        best_free = free;
        best_yaw = yaw;
      }
    }
    // The top of a pillar or of a wall is flat with headroom too, but nothing around it rises
    // above it; a floor has walls around.
    if (strict_ && enclosed < 2) return std::nullopt;
    return StartCandidate{*z, best_yaw};
  }

 private:
  static constexpr double kLift = 0.25;  // horizontal rays this high above the floor
  static constexpr double kEye = 0.5;
  static constexpr double kFar = 200.0;
  static constexpr int kHeadings = 16;
  static constexpr int kRing = 12;

  bool faces_up(const RayHit& hit) const {
    const double nz = hit.normal.z();
    return strict_ ? nz >= cos_tilt_ : std::abs(nz) >= cos_tilt_;
  }

  // The lowest floor-like surface of the column: facing up, with headroom above it.
  std::optional<double> column_floor(double x, double y) const {
    const double bottom = world_.bounds_min().z() - 1.0;
    double z_from = world_.bounds_max().z() + 1.0;
    double above = std::numeric_limits<double>::infinity();
    std::optional<double> lowest;
    for (int guard = 0; guard < 1000; ++guard) {
      const auto hit = world_.raycast({x, y, z_from}, {0.0, 0.0, -1.0}, z_from - bottom);
      if (!hit) break;
      const double z = hit->point.z();
      if (faces_up(*hit) && above - z >= o_.headroom_m) lowest = z;
      above = z;
      z_from = z - 1e-4;
    }
    return lowest;
  }

  bool free_up(double x, double y, double z) const {
    return !world_.raycast({x, y, z + 0.01}, {0.0, 0.0, 1.0}, o_.headroom_m);
  }

  // Flat floor with headroom on rings of half and the full clear radius, and no wall between
  // the centre and the outer ring.
  bool room_around(double x, double y, double z) const {
    if (!free_up(x, y, z)) return false;
    for (int k = 0; k < kRing; ++k) {
      const double a = 2.0 * M_PI * k / kRing;
      const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0.0);
      if (world_.raycast({x, y, z + kLift}, dir, o_.clear_radius_m)) return false;
      for (const double r : {0.5 * o_.clear_radius_m, o_.clear_radius_m}) {
        const double px = x + r * dir.x();
        const double py = y + r * dir.y();
        const auto h = world_.floor_below(px, py, z + kLift, kLift + o_.max_height_step_m);
        if (!h || std::abs(*h - z) > o_.max_height_step_m || !free_up(px, py, *h)) return false;
      }
    }
    return true;
  }

  const World& world_;
  const StartSearchOptions& o_;
  bool strict_;
  double cos_tilt_;
};

std::optional<StartPose> search_start(const World& world, const StartSearchOptions& o,
                                      bool strict) {
  const double s = o.spacing_m;
  const Eigen::Vector3d lo = world.bounds_min();
  const Eigen::Vector3d hi = world.bounds_max();
  const auto ci = static_cast<std::int64_t>(std::llround(o.near_x / s));
  const auto cj = static_cast<std::int64_t>(std::llround(o.near_y / s));
  const auto i0 = static_cast<std::int64_t>(std::floor(lo.x() / s));
  const auto i1 = static_cast<std::int64_t>(std::ceil(hi.x() / s));
  const auto j0 = static_cast<std::int64_t>(std::floor(lo.y() / s));
  const auto j1 = static_cast<std::int64_t>(std::ceil(hi.y() / s));
  const std::int64_t k_max = std::max({ci - i0, i1 - ci, cj - j0, j1 - cj, std::int64_t{0}});
  const StartProbe probe(world, o, strict);
  std::optional<StartPose> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  std::size_t evaluated = 0;
  auto consider = [&](std::int64_t i, std::int64_t j) {
    if (i < i0 || i > i1 || j < j0 || j > j1) return;
    ++evaluated;
    const double x = static_cast<double>(i) * s;
    const double y = static_cast<double>(j) * s;
    const double dx = x - o.near_x;
    const double dy = y - o.near_y;
    if (dx * dx + dy * dy >= best_d2) return;
    const auto c = probe.evaluate(x, y);
    if (!c) return;
    const double dz = c->z - o.near_z;
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = StartPose{x, y, c->yaw, c->z};
    }
  };
  for (std::int64_t k = 0; k <= k_max && evaluated < o.max_candidates; ++k) {
    // Every point of ring k is at least (k - 1/sqrt 2) s from (near_x, near_y).
    const double bound = std::max(0.0, (static_cast<double>(k) - 0.7072) * s);
    if (bound * bound > best_d2) break;
    if (k == 0) {
      consider(ci, cj);
      continue;
    }
    for (std::int64_t d = -k; d < k; ++d) {  // the ring, counter-clockwise from its corner
      consider(ci + k, cj + d);
      consider(ci - d, cj + k);
      consider(ci - k, cj - d);
      consider(ci + d, cj - k);
    }
  }
  return best;
}

}  // namespace

std::optional<StartPose> find_start_pose(const World& world, const StartSearchOptions& options) {
  if (!(options.spacing_m > 0.0) || !(options.headroom_m >= 0.0) ||
      !(options.clear_radius_m >= 0.0) || !(options.max_height_step_m >= 0.0)) {
    throw std::invalid_argument("find_start_pose: spacing must be positive, the rest >= 0");
  }
  // First as a well-made model has it (floors wound to face up, walls around); failing that,
  // any flat surface with room.
  if (auto s = search_start(world, options, true)) return s;
  return search_start(world, options, false);
}

World load_world_file(const std::string& path, const MeshLoadOptions& options,
                      std::optional<StartPose> start, MeshLoadReport* report) {
  TriangleMesh mesh = load_mesh(path, options, report);
  const std::string name = std::filesystem::path(path).stem().string();
  World world(name, std::move(mesh), start.value_or(StartPose{}));
  if (!start) {
    const auto found = find_start_pose(world);
    if (!found) fail(path, "found no floor to start on (give the start explicitly)");
    world.set_start(*found);
  }
  return world;
}

}  // namespace burrow::sim
