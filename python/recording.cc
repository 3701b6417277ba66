// The recorded-data readers of `burrow map` (src/recording): PCD, PLY and x y z clouds, poses
// files, folders of clouds with their poses and folders of depth images, as numpy arrays
// (docs/python.md; tests/python/test_recording.py).

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "bindings.h"
#include "burrow/recording/cloud_files.h"
#include "burrow/recording/file_sources.h"
#include "burrow/recording/poses_file.h"
#include "burrow/sensor/point_cloud.h"

namespace py = pybind11;

namespace burrow::python {
namespace {

// A (4, 4) float64 array of a pose's matrix.
py::array_t<double> pose_array(const sensor::Pose& pose) {
  py::array_t<double> out({py::ssize_t{4}, py::ssize_t{4}});
  auto w = out.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) w(i, j) = pose.matrix()(i, j);
  }
  return out;
}

// An (N, 3) float32 array of the cloud's points, in their order.
py::array_t<float> points_array(const sensor::PointCloud& cloud) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  if (!cloud.empty()) {
    std::memcpy(out.mutable_data(), cloud.points.data(), cloud.size() * sizeof(Eigen::Vector3f));
  }
  return out;
}

using Parser = sensor::PointCloud (*)(std::span<const std::uint8_t>, const std::string&);

// The file through one parser, without the GIL; io::FormatError (an OSError) names the file.
py::array_t<float> read_with(const std::filesystem::path& path, Parser parse) {
  sensor::PointCloud cloud;
  {
    py::gil_scoped_release unlocked;
    cloud = parse(recording::read_file_bytes(path), path.string());
  }
  return points_array(cloud);
}

py::array_t<float> read_cloud(const std::filesystem::path& path,
                              std::optional<std::string> format) {
  recording::CloudFormat f;
  if (format) {
    if (*format == "pcd") {
      f = recording::CloudFormat::kPcd;
    } else if (*format == "ply") {
      f = recording::CloudFormat::kPly;
    } else if (*format == "xyz") {
      f = recording::CloudFormat::kXyz;
    } else {
      throw py::value_error("format must be 'pcd', 'ply' or 'xyz', got '" + *format + "'");
    }
  } else {
    const auto by_name = recording::cloud_format_of(path);
    if (!by_name) {
      throw py::value_error(path.string() +
                            ": unknown cloud file extension (expected .pcd, .ply, .xyz, .txt or "
                            ".dat); give format='pcd', 'ply' or 'xyz'");
    }
    f = *by_name;
  }
  switch (f) {
    case recording::CloudFormat::kPcd:
      return read_with(path, &recording::parse_pcd);
    case recording::CloudFormat::kPly:
      return read_with(path, &recording::parse_ply);
    case recording::CloudFormat::kXyz:
      break;
  }
  return read_with(path, &recording::parse_xyz);
}

py::tuple read_poses(const std::filesystem::path& path) {
  std::vector<recording::PoseEntry> entries;
  {
    py::gil_scoped_release unlocked;
    entries = recording::parse_poses(recording::read_file_bytes(path), path.string());
  }
  py::list files;
  py::array_t<double> poses(
      {static_cast<py::ssize_t>(entries.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto w = poses.mutable_unchecked<3>();
  for (std::size_t k = 0; k < entries.size(); ++k) {
    files.append(entries[k].file);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        w(static_cast<py::ssize_t>(k), i, j) = entries[k].pose.matrix()(i, j);
      }
    }
  }
  return py::make_tuple(std::move(files), std::move(poses));
}

// A recording's frames, one per next(): what `burrow map` maps, in its order.
class Recording {
 public:
  Recording(std::unique_ptr<sensor::CloudSource> source, std::size_t frames,
            std::optional<recording::PinholeIntrinsics> intrinsics)
      : source_(std::move(source)), frames_(frames), intrinsics_(intrinsics) {}

  // (points, sensor_pose, time); StopIteration at the end.
  py::tuple next() {
    sensor::StampedCloud frame;
    bool more = false;
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> lock(mutex_);
      more = source_->next(frame);
    }
    if (!more) throw py::stop_iteration();
    return py::make_tuple(points_array(frame.points), pose_array(frame.sensor_pose), frame.stamp_s);
  }

  std::size_t frames() const { return frames_; }
  std::string description() const { return source_->describe(); }
  py::object intrinsics() const {
    if (!intrinsics_) return py::none();
    py::dict d;
    d["fx"] = intrinsics_->fx;
    d["fy"] = intrinsics_->fy;
    d["cx"] = intrinsics_->cx;
    d["cy"] = intrinsics_->cy;
    d["skew"] = intrinsics_->skew;
    return d;
  }

 private:
  std::unique_ptr<sensor::CloudSource> source_;
  std::size_t frames_ = 0;
  std::optional<recording::PinholeIntrinsics> intrinsics_;
  std::mutex mutex_;
};

// `--up` of burrow map: the rotation that makes this axis of the recording the map's +z, nothing
// for +z itself.
std::optional<sensor::Pose> up_rotation(const std::string& up) {
  const auto rotation = recording::up_axis_rotation(up);
  if (!rotation) throw py::value_error("up must be +x, -x, +y, -y, +z or -z, got '" + up + "'");
  if (rotation->isApprox(sensor::Pose::Identity())) return std::nullopt;
  return rotation;
}

std::unique_ptr<sensor::CloudSource> reframed(std::unique_ptr<sensor::CloudSource> source,
                                              const std::optional<sensor::Pose>& rotation) {
  if (!rotation) return source;
  return std::make_unique<recording::ReframedSource>(std::move(source), *rotation);
}

std::unique_ptr<Recording> read_cloud_folder(const std::filesystem::path& folder,
                                             const std::filesystem::path& poses,
                                             const std::string& up) {
  const std::optional<sensor::Pose> rotation = up_rotation(up);
  std::unique_ptr<recording::CloudFolderSource> source;
  {
    py::gil_scoped_release unlocked;
    source = std::make_unique<recording::CloudFolderSource>(folder, poses);
  }
  const std::size_t frames = source->frames();
  return std::make_unique<Recording>(reframed(std::move(source), rotation), frames, std::nullopt);
}

std::unique_ptr<Recording> read_depth_folder(const std::filesystem::path& folder,
                                             double depth_scale, double max_depth, int pixel_stride,
                                             const std::string& up) {
  const std::optional<sensor::Pose> rotation = up_rotation(up);
  recording::DepthConversion conversion;
  conversion.units_per_metre = depth_scale;
  conversion.max_depth_m = max_depth;
  conversion.stride = pixel_stride;
  std::unique_ptr<recording::DepthFolderSource> source;
  {
    py::gil_scoped_release unlocked;
    source = std::make_unique<recording::DepthFolderSource>(folder, conversion);
  }
  const std::size_t frames = source->frames();
  const recording::PinholeIntrinsics k = source->intrinsics();
  return std::make_unique<Recording>(reframed(std::move(source), rotation), frames, k);
}

}  // namespace

void bind_recording(py::module_& m) {
  py::class_<Recording>(
      m, "Recording",
      "The frames of a recording, read one at a time as `burrow map` reads them: iterate to get "
      "(points, sensor_pose, time) per frame, points an (N, 3) float32 array in the sensor "
      "frame (NaN or inf where a driver marked no return, as stored), sensor_pose a 4x4 float64 "
      "map <- sensor transform (the up axis applied), time the frame's index (0.0, 1.0, ...: "
      "these layouts carry no time). Made by read_cloud_folder() and read_depth_folder(). A "
      "frame whose file is missing or malformed raises OSError and is passed: iterating on "
      "skips it, as burrow map --skip-bad does.")
      .def("__iter__", [](Recording& self) -> Recording& { return self; })
      .def("__next__", &Recording::next,
           "The next frame (points, sensor_pose, time); StopIteration at the end.")
      .def("__len__", &Recording::frames, "How many frames the recording holds.")
      .def_property_readonly("frames", &Recording::frames, "How many frames the recording holds.")
      .def_property_readonly("description", &Recording::description,
                             "What is read, e.g. 'folder scans (12 clouds)'.")
      .def_property_readonly(
          "intrinsics", &Recording::intrinsics,
          "A depth folder's pinhole intrinsics {'fx', 'fy', 'cx', 'cy', 'skew'} (pixels); None "
          "for a folder of clouds.");

  m.def("read_cloud", &read_cloud, py::arg("path"), py::arg("format") = py::none(),
        "The points of a cloud file as an (N, 3) float32 array, in the file's order and frame "
        "(NaN or inf kept). format: 'pcd', 'ply' or 'xyz' (x y z text); default: by the "
        "extension (.pcd, .ply; .xyz, .txt or .dat for text). The subsets burrow reads are in "
        "docs/file-formats.md. Raises OSError naming the file and the problem for a missing, "
        "unreadable or malformed file, ValueError for an unknown format or extension.");
  m.def(
      "read_pcd",
      [](const std::filesystem::path& path) { return read_with(path, &recording::parse_pcd); },
      py::arg("path"),
      "The points of a PCD file (ascii, binary or binary_compressed; x, y, z of type F) as an "
      "(N, 3) float32 array. Raises OSError naming the file and the problem.");
  m.def(
      "read_ply",
      [](const std::filesystem::path& path) { return read_with(path, &recording::parse_ply); },
      py::arg("path"),
      "The vertices of a PLY file (ascii or binary_little_endian; x, y, z float or double) as "
      "an (N, 3) float32 array. Raises OSError naming the file and the problem.");
  m.def(
      "read_xyz",
      [](const std::filesystem::path& path) { return read_with(path, &recording::parse_xyz); },
      py::arg("path"),
      "The points of an x y z text file (a point a line; blank and '#' lines skipped) as an "
      "(N, 3) float32 array. Raises OSError naming the file and the line.");
  m.def("read_poses", &read_poses, py::arg("path"),
        "A poses file ('file x y z qx qy qz qw' a line): (files, poses), files the list of "
        "cloud file names and poses an (M, 4, 4) float64 array of map <- sensor transforms "
        "(the quaternions normalised). Raises OSError naming the file and the line.");
  m.def("read_cloud_folder", &read_cloud_folder, py::arg("folder"), py::arg("poses"),
        py::arg("up") = "+z",
        "The Recording of a folder of clouds and its poses file (burrow map --clouds DIR "
        "--poses FILE): the clouds in the poses file's order. up: the recording's axis that "
        "points up, '+x' ... '-z', as --up. Raises OSError when the folder or the poses file is "
        "missing or malformed or names a missing cloud or an unknown extension (before any "
        "frame is read), ValueError for a bad up.");
  m.def("read_depth_folder", &read_depth_folder, py::arg("folder"), py::arg("depth_scale") = 1000.0,
        py::arg("max_depth") = 10.0, py::arg("pixel_stride") = 1, py::arg("up") = "+z",
        "The Recording of a folder of depth images in the 3DMatch layout (burrow map --depth "
        "DIR): camera-intrinsics.txt, frame-NNNNNN.depth.png (16-bit) and frame-NNNNNN.pose.txt "
        "(4x4 camera-to-world) per frame, in name order; each frame's points are its pixels' "
        "(camera optical frame). depth_scale: depth units per metre; max_depth: deeper samples "
        "are dropped, metres; pixel_stride: every N-th pixel of every N-th row; up: as "
        "read_cloud_folder(). Raises OSError when the intrinsics are missing or malformed, a "
        "depth image has no pose file or there is no frame, ValueError for a bad option.");
}

}  // namespace burrow::python
