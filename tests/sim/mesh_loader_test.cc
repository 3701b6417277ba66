#include "burrow/sim/mesh_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

namespace burrow::sim {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::path(::testing::TempDir()) /
            (std::string("burrow_sim_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

 private:
  fs::path path_;
};

Eigen::Vector3f normal_of(const TriangleMesh& m, std::size_t t) {
  const Eigen::Vector3i& f = m.triangles[t];
  return (m.vertices[f[1]] - m.vertices[f[0]])
      .cross(m.vertices[f[2]] - m.vertices[f[0]])
      .normalized();
}

void expect_vertex(const TriangleMesh& m, const Eigen::Vector3f& p, float tol = 1e-5f) {
  for (const Eigen::Vector3f& v : m.vertices) {
    if ((v - p).norm() <= tol) return;
  }
  ADD_FAILURE() << "no vertex at (" << p.transpose() << ")";
}

// One triangle, instanced twice under nested node matrices (a translation by 500 units, then a
// scale by 2; the second instance also mirrored in x), in a centimetre file whose header claims
// Z_UP.
constexpr const char* kCollada = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-pos">
          <float_array id="tri-pos-array" count="9">0 0 0 100 0 0 0 100 0</float_array>
          <technique_common>
            <accessor source="#tri-pos-array" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="outer" name="outer">
        <matrix>1 0 0 500 0 1 0 0 0 0 1 0 0 0 0 1</matrix>
        <node id="inner" name="inner">
          <matrix>2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1</matrix>
          <instance_geometry url="#tri"/>
        </node>
        <node id="mirror" name="mirror">
          <matrix>-1 0 0 0 0 1 0 1000 0 0 1 0 0 0 0 1</matrix>
          <instance_geometry url="#tri"/>
        </node>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
)";

TEST(MeshLoader, ColladaAppliesNodeTransformsAndTheUnit) {
  ScratchDir dir;
  MeshLoadOptions options;
  options.up = UpAxis::kPlusZ;
  MeshLoadReport report;
  const TriangleMesh m = load_mesh(dir.write("nodes.dae", kCollada), options, &report);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_NEAR(report.unit_scale, 0.01, 1e-8);
  EXPECT_EQ(report.up, UpAxis::kPlusZ);
  // inner: (p * 2 + 500 cm in x) in metres.
  expect_vertex(m, {5.0f, 0.0f, 0.0f});
  expect_vertex(m, {7.0f, 0.0f, 0.0f});
  expect_vertex(m, {5.0f, 2.0f, 0.0f});
  // mirror: (-x + 500, y + 1000) cm.
  expect_vertex(m, {5.0f, 10.0f, 0.0f});
  expect_vertex(m, {4.0f, 10.0f, 0.0f});
  expect_vertex(m, {5.0f, 11.0f, 0.0f});
  // The mirrored instance keeps the facing the file gave the triangle (+z).
  EXPECT_NEAR(normal_of(m, 0).z(), 1.0f, 1e-6f);
  EXPECT_NEAR(normal_of(m, 1).z(), 1.0f, 1e-6f);
}

TEST(MeshLoader, ObjIsTriangulatedAndDegenerateTrianglesDropped) {
  ScratchDir dir;
  const std::string obj =
      "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 4 0 0\nv 6 0 0\n"
      "f 1 2 3 4\n"  // a quad: two triangles
      "f 1 5 6\n";   // collinear: no area
  MeshLoadOptions options;
  options.up = UpAxis::kPlusZ;
  MeshLoadReport report;
  const TriangleMesh m = load_mesh(dir.write("quad.obj", obj), options, &report);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(report.triangles_read, 3u);
  EXPECT_EQ(report.degenerate_dropped, 1u);
  double area = 0.0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3i& f = m.triangles[t];
    area += 0.5 *
            (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
    EXPECT_NEAR(normal_of(m, t).z(), 1.0f, 1e-6f);
  }
  EXPECT_NEAR(area, 2.0, 1e-6);
}

TEST(MeshLoader, PlyAndAsciiStlLoad) {
  ScratchDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 1\n3 0 1\n3 2 1\n0 2 1\n3 0 1 2\n3 0 2 3\n";
  MeshLoadOptions options;
  options.up = UpAxis::kPlusZ;
  const TriangleMesh p = load_mesh(dir.write("plate.ply", ply), options);
  EXPECT_EQ(p.triangles.size(), 2u);
  expect_vertex(p, {3.0f, 2.0f, 1.0f});
  const std::string stl =
      "solid plate\n"
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n endloop\n"
      "endfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\n"
      "endfacet\nendsolid plate\n";
  const TriangleMesh s = load_mesh(dir.write("plate.stl", stl), options);
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.vertices.size(), 4u);  // identical vertices merged
  expect_vertex(s, {1.0f, 1.0f, 0.0f});
}

// PLY files Debian's assimp does not survive are refused by load_mesh before assimp reads them,
// naming the file and the fault: a header claiming more elements than the bytes after it hold
// (assimp reserved 2.4 GB for the binary one), and headers or data it read past the end of the
// file for ever on.
TEST(MeshLoader, PlyFilesAssimpDoesNotSurviveAreRefusedNamingTheFault) {
  ScratchDir dir;
  const std::string head =
      "element vertex 200000000\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const std::string one_x = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n";
  struct Case {
    const char* name;
    std::string text;
    const char* message;
  };
  const Case cases[] = {
      {"ascii.ply", "ply\nformat ascii 1.0\n" + head + "0 0 0\n",
       "claims 200000000 vertex elements"},
      {"binary.ply", "ply\nformat binary_little_endian 1.0\n" + head + std::string(12, '\0'),
       "claims 200000000 vertex elements"},
      // Faces past the vertices: the running total counts.
      {"faces.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
       "property float y\nproperty float z\nelement face 1000\n"
       "property list uchar int vertex_indices\nend_header\n" +
           std::string(36 + 13, '\0'),
       "claims 1000 face elements"},
      {"negative.ply",
       "ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nend_header\n0\n",
       "element count '-1' is not a non-negative integer"},
      {"no_end.ply", one_x + "end_headep\n0\n", "line 5 ('end_headep') is not a PLY header line"},
      {"seend.ply", one_x + "seend_header\n0\n", "is not a PLY header line"},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty fleat x\nend_header\n0\n",
       "unknown property type 'fleat'"},
      {"nul.ply", one_x + "end_header\n0 " + std::string(1, '\0') + "\n",
       "control byte 0 at offset 68"},
      // assimp reads a ".ply" file, or one starting with "Ply", as PLY whatever the magic says.
      {"capital.ply", "Ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
       "line 1 ('Ply') is not 'ply'"},
      {"capital.obj", "PLY\nformat ascii 1.0\nend_header\n", "line 1 ('PLY') is not 'ply'"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.write(c.name, c.text);
    try {
      load_mesh(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find(c.message), std::string::npos) << m;
    }
  }
}

// Vertex lines with more values than the header has properties shift every later value (assimp
// reads tokens): here the face reads a count of 0. Debian's assimp then aborts the process in its
// triangulation (ai_assert); load_mesh checks the faces before any post-processing.
TEST(MeshLoader, FacesWithoutVerticesAreRefusedBeforeAssimpPostProcessing) {
  ScratchDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0 3\n0 1 2\n";
  const std::string path = dir.write("shifted.ply", ply);
  try {
    load_mesh(path);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("has no vertices"), std::string::npos) << e.what();
  }
}

// The smallest data a header allows is accepted: an ASCII file without the last newline and a
// binary file of exactly the stated size.
TEST(MeshLoader, PlyOfExactlyTheStatedSizeLoads) {
  ScratchDir dir;
  const std::string head =
      "element vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  MeshLoadOptions options;
  options.up = UpAxis::kPlusZ;
  const TriangleMesh a = load_mesh(
      dir.write("tight.ply", "ply\nformat ascii 1.0\n" + head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2"),
      options);
  EXPECT_EQ(a.triangles.size(), 1u);
  std::string body;
  auto put = [&body](const auto& v) { body.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  for (const float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(v);
  put(static_cast<std::uint8_t>(3));
  for (const std::int32_t i : {0, 1, 2}) put(i);
  ASSERT_EQ(body.size(), 36u + 13u);
  const TriangleMesh b = load_mesh(
      dir.write("tight_binary.ply", "ply\nformat binary_little_endian 1.0\n" + head + body),
      options);
  EXPECT_EQ(b.triangles.size(), 1u);
  expect_vertex(b, {0.0f, 1.0f, 0.0f});
}

// One reader over several files (a refused one in between) reads each as load_mesh does.
TEST(MeshLoader, OneReaderReadsEveryFileAsLoadMeshDoes) {
  ScratchDir dir;
  const std::string obj = dir.write("quad.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const std::string dae = dir.write("nodes.dae", kCollada);
  const std::string broken = dir.write("broken.ply", "ply\nformat ascii 1.0\nend_headerx\n");
  MeshReader reader;
  for (int round = 0; round < 2; ++round) {
    for (const std::string& path : {obj, dae}) {
      MeshLoadReport a, b;
      const TriangleMesh ma = reader.read(path, {}, &a);
      const TriangleMesh mb = load_mesh(path, {}, &b);
      ASSERT_EQ(ma.vertices.size(), mb.vertices.size()) << path;
      ASSERT_EQ(ma.triangles.size(), mb.triangles.size()) << path;
      for (std::size_t v = 0; v < ma.vertices.size(); ++v) {
        EXPECT_EQ(ma.vertices[v], mb.vertices[v]) << path;
      }
      for (std::size_t t = 0; t < ma.triangles.size(); ++t) {
        EXPECT_EQ(ma.triangles[t], mb.triangles[t]) << path;
      }
      EXPECT_EQ(a.up, b.up);
      EXPECT_EQ(a.unit_scale, b.unit_scale);
      EXPECT_THROW(reader.read(broken), std::runtime_error);
    }
  }
}

TEST(MeshLoader, ChosenUpAxisBecomesPlusZByAProperRotation) {
  ScratchDir dir;
  const std::string path = dir.write("tri.obj", "v 1 2 3\nv 2 2 3\nv 1 4 3\nf 1 2 3\n");
  // Where the file's vertex (1, 2, 3) lands for each choice: the chosen axis becomes +z.
  const std::array<std::pair<UpAxis, Eigen::Vector3f>, 6> cases{{
      {UpAxis::kPlusZ, {1, 2, 3}},
      {UpAxis::kMinusZ, {1, -2, -3}},
      {UpAxis::kPlusY, {1, -3, 2}},
      {UpAxis::kMinusY, {1, 3, -2}},
      {UpAxis::kPlusX, {-3, 2, 1}},
      {UpAxis::kMinusX, {3, 2, -1}},
  }};
  for (const auto& [up, expected] : cases) {
    MeshLoadOptions options;
    options.up = up;
    MeshLoadReport report;
    const TriangleMesh m = load_mesh(path, options, &report);
    EXPECT_EQ(report.up, up);
    ASSERT_EQ(m.vertices.size(), 3u);
    EXPECT_TRUE(m.vertices[0].isApprox(expected))
        << to_string(up) << ": " << m.vertices[0].transpose();
    // The file's normal is +z; after rotating, it is the image of +z, and the triangle keeps
    // its winding (same area, normal of unit length along one axis).
    const Eigen::Vector3f n = normal_of(m, 0);
    EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0f, 1e-6f);
    const float image_z = (up == UpAxis::kPlusZ || up == UpAxis::kMinusZ)
                              ? (up == UpAxis::kPlusZ ? 1.0f : -1.0f)
                              : 0.0f;
    EXPECT_NEAR(n.z(), image_z, 1e-6f) << to_string(up);
  }
}

// A room 20 x 8 x 3 (floor at z = 0) with crates on the floor, in the map frame.
TriangleMesh box_room(bool crates, bool inward) {
  TriangleMesh m;
  auto box = [&](Eigen::Vector3f lo, Eigen::Vector3f hi, bool in) {
    const auto base = static_cast<int>(m.vertices.size());
    for (int k = 0; k < 8; ++k) {
      m.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                              (k & 4) ? hi.z() : lo.z());
    }
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
      if (in) {
        m.triangles.emplace_back(base + q[0], base + q[2], base + q[1]);
        m.triangles.emplace_back(base + q[0], base + q[3], base + q[2]);
      } else {
        m.triangles.emplace_back(base + q[0], base + q[1], base + q[2]);
        m.triangles.emplace_back(base + q[0], base + q[2], base + q[3]);
      }
    }
  };
  box({0, 0, 0}, {20, 8, 3}, inward);
  if (crates) {
    box({2, 2, 0}, {4, 3, 0.6f}, !inward);
    box({9, 5, 0}, {10.5f, 6.5f, 0.8f}, !inward);
    box({15, 1, 0}, {17, 2, 0.5f}, !inward);
  }
  return m;
}

// Proper rotations taking +z to each axis (independent of the loader's own table).
Eigen::Vector3f embed(const Eigen::Vector3f& p, UpAxis up) {
  switch (up) {
    case UpAxis::kPlusX:
      return {p.z(), p.y(), -p.x()};
    case UpAxis::kMinusX:
      return {-p.z(), p.y(), p.x()};
    case UpAxis::kPlusY:
      return {p.x(), p.z(), -p.y()};
    case UpAxis::kMinusY:
      return {p.x(), -p.z(), p.y()};
    case UpAxis::kMinusZ:
      return {p.x(), -p.y(), -p.z()};
    default:
      return p;
  }
}

TEST(MeshLoader, DetectsTheUpAxisOfARotatedRoom) {
  for (const bool inward : {true, false}) {
    for (const UpAxis up : {UpAxis::kPlusX, UpAxis::kMinusX, UpAxis::kPlusY, UpAxis::kMinusY,
                            UpAxis::kPlusZ, UpAxis::kMinusZ}) {
      TriangleMesh m = box_room(true, inward);
      for (Eigen::Vector3f& v : m.vertices) v = embed(v, up) + Eigen::Vector3f(100, -50, 7);
      EXPECT_EQ(detect_up_axis(m), up) << to_string(up) << (inward ? " inward" : " outward");
      // After orienting, the crates stand on the floor at the bottom.
      EXPECT_EQ(orient_up(m, UpAxis::kAuto), up);
      float lo = 1e9f;
      float hi = -1e9f;
      for (const Eigen::Vector3f& v : m.vertices) {
        lo = std::min(lo, v.z());
        hi = std::max(hi, v.z());
      }
      EXPECT_NEAR(hi - lo, 3.0f, 1e-4f);
      int crate_tops = 0;
      for (const Eigen::Vector3f& v : m.vertices) {
        if (std::abs(v.z() - lo - 0.6f) < 1e-4f) ++crate_tops;
      }
      EXPECT_EQ(crate_tops, 4) << to_string(up);
    }
  }
}

TEST(MeshLoader, SymmetricRoomTieGoesToTheSideNearTheOrigin) {
  TriangleMesh m = box_room(false, true);  // floor at 0, origin on the floor
  EXPECT_EQ(detect_up_axis(m), UpAxis::kPlusZ);
  for (Eigen::Vector3f& v : m.vertices) v.z() -= 3.0f;  // now the origin is on the ceiling
  EXPECT_EQ(detect_up_axis(m), UpAxis::kMinusZ);
}

TEST(MeshLoader, ErrorsNameTheFile) {
  ScratchDir dir;
  auto expect_error = [](const std::string& path) {
    try {
      load_mesh(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error((fs::path(::testing::TempDir()) / "no_such_mesh_file.dae").string());
  expect_error(dir.write("garbage.stl", std::string("\x01\x02\x03") + " not a mesh"));
  expect_error(dir.write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\n"));
  expect_error(dir.write("unknown.xyz123", "hello"));
}

TEST(MeshLoader, ParsesUpAxisNames) {
  for (const UpAxis up : {UpAxis::kAuto, UpAxis::kPlusX, UpAxis::kMinusX, UpAxis::kPlusY,
                          UpAxis::kMinusY, UpAxis::kPlusZ, UpAxis::kMinusZ}) {
    EXPECT_EQ(parse_up_axis(to_string(up)), up);
  }
  EXPECT_EQ(parse_up_axis("y"), UpAxis::kPlusY);
  EXPECT_FALSE(parse_up_axis("up"));
  EXPECT_FALSE(parse_up_axis("+w"));
}

TEST(MeshLoader, StartPoseIsOnTheFloorNearTheOriginWithRoomAround) {
  // A room around the origin with a small crate right at the origin: the start is on the floor
  // next to it (the crate's top is too small to stand on), at least the clear radius away.
  TriangleMesh m;
  {
    TriangleMesh room = box_room(false, true);
    for (Eigen::Vector3f& v : room.vertices) v += Eigen::Vector3f(-10, -4, 0);
    m = std::move(room);
    const auto base = static_cast<int>(m.vertices.size());
    const TriangleMesh crate = [] {
      TriangleMesh c = box_room(false, false);
      for (Eigen::Vector3f& v : c.vertices) {
        v = Eigen::Vector3f(v.x() / 20.0f * 0.6f - 0.3f, v.y() / 8.0f * 0.6f - 0.3f, v.z() / 3.0f);
      }
      return c;
    }();
    for (const Eigen::Vector3f& v : crate.vertices) m.vertices.push_back(v);
    for (const Eigen::Vector3i& t : crate.triangles) {
      m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
  }
  const World world("room", std::move(m), StartPose{});
  const auto start = find_start_pose(world);
  ASSERT_TRUE(start);
  ASSERT_TRUE(start->z);
  EXPECT_NEAR(*start->z, 0.0, 1e-6);
  const double d = std::hypot(start->x, start->y);
  EXPECT_GE(d, 0.3 + 0.75 - 1e-9);  // the crate's half size + the clear radius...
  EXPECT_LE(d, 0.3 * std::sqrt(2.0) + 0.75 + 0.25 * std::sqrt(2.0));  // ...and nearly the nearest
  // The heading looks down the room's long axis, not into a nearby wall.
  EXPECT_GT(std::abs(std::cos(start->yaw)), 0.7);
}

TEST(MeshLoader, LoadWorldFileFindsOrTakesTheStart) {
  ScratchDir dir;
  std::string obj;
  const TriangleMesh room = box_room(true, true);
  for (const Eigen::Vector3f& v : room.vertices) {
    obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
           std::to_string(v.z()) + "\n";
  }
  for (const Eigen::Vector3i& t : room.triangles) {
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
           std::to_string(t[2] + 1) + "\n";
  }
  const std::string path = dir.write("room.obj", obj);
  const World found = load_world_file(path);
  EXPECT_EQ(found.name(), "room");
  ASSERT_TRUE(found.start().z);
  EXPECT_NEAR(*found.start().z, 0.0, 1e-6);
  EXPECT_LT(std::hypot(found.start().x, found.start().y), 1.5);  // the room's corner is the origin
  const World given = load_world_file(path, {}, StartPose{12.0, 4.0, 1.0, std::nullopt});
  EXPECT_DOUBLE_EQ(given.start().x, 12.0);
  EXPECT_DOUBLE_EQ(given.start().yaw, 1.0);
  EXPECT_NEAR(*given.start().z, 0.0, 1e-6);
  // A wall alone has nowhere to stand.
  const std::string wall = dir.write("wall.obj", "v 0 0 0\nv 5 0 0\nv 5 0 3\nv 0 0 3\nf 1 2 3 4\n");
  MeshLoadOptions up_z;
  up_z.up = UpAxis::kPlusZ;
  EXPECT_THROW(load_world_file(wall, up_z), std::runtime_error);
}

// The real mine meshes (../shared/data/worlds, see its README): not part of the repository.
struct RealMesh {
  const char* file;
  UpAxis up;
  std::array<float, 6> extent;  // x, y, z ranges after the up axis is made +z
};

class RealMeshes : public ::testing::TestWithParam<RealMesh> {};

TEST_P(RealMeshes, LoadUprightWithTheReadmeExtentsAndAStartOnTheFloor) {
  const fs::path path = fs::path(BURROW_SHARED_DIR) / "data" / "worlds" / GetParam().file;
  if (!fs::exists(path)) {
    GTEST_SKIP() << "the real mine meshes are not here (" << path.string()
                 << "); they are not part of the repository";
  }
  MeshLoadReport report;
  const World world = load_world_file(path.string(), {}, std::nullopt, &report);
  EXPECT_EQ(report.up, GetParam().up);
  const auto& e = GetParam().extent;
  EXPECT_NEAR(world.bounds_min().x(), e[0], 0.05);
  EXPECT_NEAR(world.bounds_max().x(), e[1], 0.05);
  EXPECT_NEAR(world.bounds_min().y(), e[2], 0.05);
  EXPECT_NEAR(world.bounds_max().y(), e[3], 0.05);
  EXPECT_NEAR(world.bounds_min().z(), e[4], 0.05);
  EXPECT_NEAR(world.bounds_max().z(), e[5], 0.05);
  const double height = world.bounds_max().z() - world.bounds_min().z();
  EXPECT_LT(height, 7.0);  // mines are flat: the height is the smallest extent
  const StartPose& s = world.start();
  ASSERT_TRUE(s.z);
  // On a floor (in the lower part of the mine, not a roof) with headroom and room around.
  const auto floor = world.floor_below(s.x, s.y, *s.z + 0.3, 0.6);
  ASSERT_TRUE(floor);
  EXPECT_NEAR(*floor, *s.z, 1e-3);
  EXPECT_LT(*s.z - world.bounds_min().z(), 0.5 * height);
  EXPECT_FALSE(world.raycast({s.x, s.y, *s.z + 0.01}, {0.0, 0.0, 1.0}, 1.5));
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4.0;
    EXPECT_FALSE(world.raycast({s.x, s.y, *s.z + 0.3}, {std::cos(a), std::sin(a), 0.0}, 0.7));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Mines, RealMeshes,
    ::testing::Values(
        RealMesh{
            "pittsburgh_mine.dae", UpAxis::kPlusZ, {0.0f, 252.33f, -327.24f, 0.0f, 0.0f, 2.75f}},
        RealMesh{"edgar_mine.dae", UpAxis::kPlusY, {-1.0f, 286.72f, -506.08f, 1.0f, -1.0f, 5.62f}},
        RealMesh{"Edgar_Section_03.DAE",
                 UpAxis::kPlusY,
                 {-58.76f, -18.43f, -108.11f, -54.02f, -1.54f, 4.26f}}),
    [](const ::testing::TestParamInfo<RealMesh>& param_info) {
      std::string n = param_info.param.file;
      for (char& c : n) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return n;
    });

}  // namespace
}  // namespace burrow::sim
