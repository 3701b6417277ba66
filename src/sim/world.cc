#include "burrow/sim/world.h"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "burrow/map/checksum.h"

namespace burrow::sim {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// The smallest distance a hit may have: hits must lie in (0, max_range], and Embree's range is
// inclusive at both ends. The smallest normal float, so that denormals-are-zero mode (which
// applications set for Embree's speed) does not turn it into 0.
constexpr float kMinDistance = std::numeric_limits<float>::min();

// Rays cast per packet by raycast_fan. Measured on a 61 440-ray camera fan and a 16 x 1024 lidar
// fan in the network world and the Pittsburgh mine (AVX-512 machine, Embree 3.13): a loop of
// rtcIntersect1 takes 120-190 ns a ray; 16-ray packets with the coherent flag 19-33 ns (5-6.5x),
// 8-ray packets 26-43 ns, the stream API rtcIntersect1M 19-34 ns; without the coherent flag
// packets gain only 10-25 %. The distances came out bit-identical to rtcIntersect1's.
constexpr int kPacket = 16;

[[noreturn]] void throw_embree(RTCDevice device, const char* what) {
  const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
  throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                           std::to_string(static_cast<int>(code)) + ")");
}

RTCRayHit make_ray(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = kMinDistance;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

std::uint64_t mesh_hash(const TriangleMesh& mesh) {
  std::uint64_t h =
      map::mix64(mesh.vertices.size() * 0x9e3779b97f4a7c15ULL + mesh.triangles.size());
  for (const Eigen::Vector3f& v : mesh.vertices) {
    for (int a = 0; a < 3; ++a) h = map::mix64(h ^ std::bit_cast<std::uint32_t>(v[a]));
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int a = 0; a < 3; ++a) h = map::mix64(h ^ static_cast<std::uint32_t>(t[a]));
  }
  return h;
}

// The Embree device and the committed scene. A committed scene may be traversed from any
// number of threads at once, which is what makes the const queries thread-safe.
struct World::Accel {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Bytes Embree holds for this world (buffers and BVH), counted by its memory monitor.
  std::atomic<std::int64_t> bytes{0};

  static bool monitor(void* self, ssize_t delta, bool /*post*/) {
    static_cast<Accel*>(self)->bytes += static_cast<std::int64_t>(delta);
    return true;
  }

  Accel() = default;
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;
  ~Accel() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void intersect(RTCRayHit& rh) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene, &context, &rh);
  }
};

World::World(std::string name, TriangleMesh mesh, StartPose start)
    : name_(std::move(name)), mesh_(std::move(mesh)) {
  if (mesh_.vertices.empty() || mesh_.triangles.empty()) {
    throw std::invalid_argument("world '" + name_ + "': the mesh has no triangles");
  }
  if (mesh_.triangles.size() > std::numeric_limits<std::uint32_t>::max() / 2 ||
      mesh_.vertices.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
    throw std::invalid_argument("world '" + name_ + "': the mesh is too large");
  }
  const auto nv = static_cast<std::int64_t>(mesh_.vertices.size());
  for (const Eigen::Vector3i& t : mesh_.triangles) {
    for (int a = 0; a < 3; ++a) {
      if (t[a] < 0 || t[a] >= nv) {
        throw std::invalid_argument("world '" + name_ + "': triangle index " +
                                    std::to_string(t[a]) + " out of range (" + std::to_string(nv) +
                                    " vertices)");
      }
    }
  }
  min_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  max_ = -min_;
  for (const Eigen::Vector3f& v : mesh_.vertices) {
    if (!v.allFinite()) {
      throw std::invalid_argument("world '" + name_ + "': the mesh has a non-finite vertex");
    }
    min_ = min_.cwiseMin(v.cast<double>());
    max_ = max_.cwiseMax(v.cast<double>());
  }

  accel_ = std::make_unique<Accel>();
  accel_->device = rtcNewDevice("verbose=0");
  if (!accel_->device) throw_embree(nullptr, "rtcNewDevice");
  rtcSetDeviceMemoryMonitorFunction(accel_->device, &Accel::monitor, accel_.get());
  accel_->scene = rtcNewScene(accel_->device);
  if (!accel_->scene) throw_embree(accel_->device, "rtcNewScene");
  // Robust traversal: rays through shared edges and vertices never slip between triangles,
  // which matters for sensors looking along tunnel floors made of many small triangles.
  rtcSetSceneFlags(accel_->scene, RTC_SCENE_FLAG_ROBUST);
  // Medium quality: Embree's multi-threaded builders are deterministic in this mode (high
  // quality with spatial splits is not), and it builds millions of triangles in well under a
  // second.
  rtcSetSceneBuildQuality(accel_->scene, RTC_BUILD_QUALITY_MEDIUM);

  RTCGeometry geom = rtcNewGeometry(accel_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geom) throw_embree(accel_->device, "rtcNewGeometry");
  // Embree's buffers are copies: the mesh stays a plain value type (movable, no aliasing), and
  // Embree gets the 16-byte tail padding it reads past the last vertex.
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         mesh_.vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            mesh_.triangles.size()));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw_embree(accel_->device, "rtcSetNewGeometryBuffer");
  }
  for (std::size_t k = 0; k < mesh_.vertices.size(); ++k) {
    std::memcpy(vb + 3 * k, mesh_.vertices[k].data(), 3 * sizeof(float));
  }
  for (std::size_t k = 0; k < mesh_.triangles.size(); ++k) {
    for (int a = 0; a < 3; ++a) ib[3 * k + a] = static_cast<unsigned>(mesh_.triangles[k][a]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(accel_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(accel_->scene);
  if (rtcGetDeviceError(accel_->device) != RTC_ERROR_NONE) {
    throw_embree(accel_->device, "rtcCommitScene");
  }

  set_start(start);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

std::optional<RayHit> World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double max_range) const {
  if (!(max_range > 0.0)) return std::nullopt;
  RTCRayHit rh = make_ray(origin.cast<float>(), dir.cast<float>(),
                          static_cast<float>(std::min<double>(max_range, kInf)));
  accel_->intersect(rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.distance = rh.ray.tfar;
  hit.point = origin + hit.distance * dir;
  hit.normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const float norm = hit.normal.norm();
  if (norm > 0.0f) hit.normal /= norm;
  hit.triangle = rh.hit.primID;
  return hit;
}

void World::raycast_fan(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& dirs,
                        double max_range, std::vector<float>& distances) const {
  distances.resize(dirs.size());
  if (!(max_range > 0.0)) {
    std::fill(distances.begin(), distances.end(), -1.0f);
    return;
  }
  const Eigen::Vector3f o = origin.cast<float>();
  const float tfar = static_cast<float>(std::min<double>(max_range, kInf));
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  // The rays of a sensor fan share their origin and sweep the field of view in order, so
  // neighbouring rays traverse nearly the same nodes.
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacket];
  const std::size_t n = dirs.size();
  for (std::size_t base = 0; base < n; base += kPacket) {
    const std::size_t count = std::min<std::size_t>(kPacket, n - base);
    for (int k = 0; k < kPacket; ++k) {
      const bool active = static_cast<std::size_t>(k) < count;
      valid[k] = active ? -1 : 0;
      const Eigen::Vector3f& d = dirs[active ? base + k : base];
      packet.ray.org_x[k] = o.x();
      packet.ray.org_y[k] = o.y();
      packet.ray.org_z[k] = o.z();
      packet.ray.dir_x[k] = d.x();
      packet.ray.dir_y[k] = d.y();
      packet.ray.dir_z[k] = d.z();
      packet.ray.tnear[k] = kMinDistance;
      packet.ray.tfar[k] = tfar;
      packet.ray.time[k] = 0.0f;
      packet.ray.mask[k] = 0xFFFFFFFFu;
      packet.ray.id[k] = static_cast<unsigned>(k);
      packet.ray.flags[k] = 0;
      packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, accel_->scene, &context, &packet);
    for (std::size_t k = 0; k < count; ++k) {
      distances[base + k] =
          packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? -1.0f : packet.ray.tfar[k];
    }
  }
}

std::optional<double> World::floor_below(double x, double y, double z_from, double max_drop) const {
  if (!(max_drop > 0.0)) return std::nullopt;
  RTCRayHit rh = make_ray(
      Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z_from)),
      Eigen::Vector3f(0.0f, 0.0f, -1.0f), static_cast<float>(std::min<double>(max_drop, kInf)));
  accel_->intersect(rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  // The height of the triangle's plane at (x, y), in double: exact for the stored vertices and
  // independent of the float origin of the ray (which rounds z_from). Only for a (nearly)
  // vertical triangle, hit edge-on, is the ray's own distance used.
  const Eigen::Vector3i& t = mesh_.triangles[rh.hit.primID];
  const Eigen::Vector3d a = mesh_.vertices[t[0]].cast<double>();
  const Eigen::Vector3d b = mesh_.vertices[t[1]].cast<double>();
  const Eigen::Vector3d c = mesh_.vertices[t[2]].cast<double>();
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  if (len > 0.0 && std::abs(n.z()) > 1e-3 * len) {
    const double z = a.z() - (n.x() * (x - a.x()) + n.y() * (y - a.y())) / n.z();
    return std::clamp(z, z_from - max_drop, z_from);
  }
  return z_from - static_cast<double>(rh.ray.tfar);
}

void World::set_start(const StartPose& start) {
  start_ = start;
  if (start_.z) return;
  // The lowest surface under (x, y) with headroom above it: walk down the column from above
  // the mesh, surface by surface, and keep the last one whose free space above reaches
  // kStartHeadroom (or the previous surface).
  const double top = max_.z() + 1.0;
  double z_from = top;
  double above = std::numeric_limits<double>::infinity();  // the surface above the free gap
  for (int guard = 0; guard < 10000; ++guard) {
    const auto hit = floor_below(start_.x, start_.y, z_from, z_from - min_.z() + 1.0);
    if (!hit) break;
    if (above - *hit >= kStartHeadroom) start_.z = *hit;
    above = *hit;
    // Continue just below this surface (past coincident, double-sided triangles too).
    z_from = *hit - 1e-4;
  }
}

std::size_t World::memory_bytes() const {
  return sizeof(World) + mesh_.vertices.capacity() * sizeof(Eigen::Vector3f) +
         mesh_.triangles.capacity() * sizeof(Eigen::Vector3i) + name_.capacity() +
         (accel_ ? static_cast<std::size_t>(std::max<std::int64_t>(accel_->bytes.load(), 0)) : 0);
}

}  // namespace burrow::sim
