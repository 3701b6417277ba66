// burrow.explore: a simulated exploration mission through the library (mission::run_mission),
// the mission `burrow explore` runs with the same options (docs/python.md;
// tests/python/test_mission.py compares them).

#include "burrow/mission/mission.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "bindings.h"
#include "burrow/map/storage_kind.h"

namespace py = pybind11;

namespace burrow::python {
namespace {

// What burrow.explore takes besides the config: where the outputs go and what to call.
struct ExploreCall {
  mission::MissionConfig config;
  std::optional<std::filesystem::path> out;
  py::object progress;  // None or a callable
};

// A folder of its own under the system's temporary directory, removed with the object.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string name = (std::filesystem::temp_directory_path() / "burrow-explore-XXXXXX").string();
    if (::mkdtemp(name.data()) == nullptr) {
      throw std::system_error(errno, std::generic_category(),
                              "cannot create a temporary folder for the mission's outputs");
    }
    path_ = name;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

py::dict progress_dict(const mission::MissionProgress& p) {
  py::dict d;
  d["sim_time_s"] = p.sim_time_s;
  d["max_sim_time_s"] = p.max_sim_time_s;
  d["coverage"] = p.coverage;
  d["distance_m"] = p.distance_m;
  d["decisions"] = p.decisions;
  d["known_cells"] = p.known_cells;
  return d;
}

py::dict explore(const ExploreCall& call) {
  const mission::MissionConfig& c = call.config;
  mission::validate(c);
  if (!call.out && c.autosave_period_s > 0.0) {
    throw py::value_error("autosave_period needs an out folder to save to");
  }
  if (!call.progress.is_none() && !PyCallable_Check(call.progress.ptr())) {
    throw py::value_error("progress must be a callable or None");
  }
  // Called at every coverage sample (every 2 s of simulated time): a Ctrl-C (KeyboardInterrupt)
  // or an exception of the callback ends the mission there, and is raised from explore().
  const mission::ProgressCallback progress = [&](const mission::MissionProgress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!call.progress.is_none()) call.progress(progress_dict(p));
  };
  std::optional<TemporaryFolder> scratch;
  if (!call.out) scratch.emplace();
  const std::filesystem::path out = call.out ? *call.out : scratch->path();
  mission::MissionResult result;
  {
    py::gil_scoped_release unlocked;
    result = mission::run_mission(c, out, progress);
  }
  return py::module_::import("json").attr("loads")(result.report.dump());
}

}  // namespace

void bind_mission(py::module_& m) {
  const mission::MissionConfig defaults;
  m.def(
      "explore",
      [](const std::string& world, const std::string& robot, const std::string& storage,
         const py::int_& seed, double max_sim_time, std::optional<std::filesystem::path> out,
         const std::optional<std::string>& strategy, std::optional<bool> smooth_paths,
         std::optional<int> tour_close_looks, std::optional<double> early_decision,
         std::optional<double> lookahead, bool two_way, bool tour_price_turns,
         bool perfect_localization, std::optional<py::int_> drift_seed, double drift_scale,
         double conflict_sigmas, std::optional<double> g_max, std::optional<double> robot_radius,
         std::optional<double> approach_radius, std::optional<double> approach_wide_radius,
         std::optional<int> frontier_min_cells, std::optional<int> travel_min_cells,
         bool local_only, std::optional<std::vector<double>> start, const std::string& up,
         double resolution, double autosave_period, std::optional<std::filesystem::path> resume,
         py::object progress) {
        const auto seed_of = [](const py::int_& v, const char* what) {
          if (v < py::int_(0) || v > py::int_(UINT64_MAX)) {
            throw py::value_error(std::string(what) + " must be an integer in [0, 2^64), got " +
                                  std::string(py::str(py::handle(v))));
          }
          return v.cast<std::uint64_t>();
        };
        ExploreCall call;
        mission::MissionConfig& c = call.config;
        c.world = world;
        c.robot = robot;
        c.storage = map::parse_storage_kind(storage);
        c.seed = seed_of(seed, "seed");
        c.max_sim_time_s = max_sim_time;
        if (strategy) {
          const auto s = explore::parse_strategy(*strategy);
          if (!s) {
            throw py::value_error("strategy must be 'paper', 'nearest' or 'tour', got '" +
                                  *strategy + "'");
          }
          c.options.strategy = *s;
        } else {
          c.options.strategy = robot::default_strategy(!local_only);
        }
        c.options.smooth_paths = smooth_paths;
        c.options.tour_close_looks = tour_close_looks;
        c.options.early_decision_m = early_decision;
        c.options.follower_lookahead_m = lookahead;
        c.options.two_way = two_way;
        c.options.tour_price_turns = tour_price_turns;
        c.perfect_localization = perfect_localization;
        if (drift_seed) c.drift_seed = seed_of(*drift_seed, "drift_seed");
        c.drift_scale = drift_scale;
        c.options.fusion_conflict_sigmas = conflict_sigmas;
        c.options.g_max = g_max;
        c.options.robot_radius = robot_radius;
        c.options.approach_radius_m = approach_radius;
        c.options.approach_wide_radius_m = approach_wide_radius;
        c.options.frontier_min_cells = frontier_min_cells;
        c.options.travel_min_cells = travel_min_cells;
        c.options.global_memory = !local_only;
        if (start) {
          if (start->size() < 2 || start->size() > 3) {
            throw py::value_error("start must be (x, y) or (x, y, yaw)");
          }
          sim::StartPose p;
          p.x = (*start)[0];
          p.y = (*start)[1];
          p.yaw = start->size() == 3 ? (*start)[2] : 0.0;
          c.start = p;
        }
        const auto axis = sim::parse_up_axis(up);
        if (!axis) {
          throw py::value_error("up must be auto, +x, -x, +y, -y, +z or -z, got '" + up + "'");
        }
        c.up = *axis;
        c.options.resolution = resolution;
        c.autosave_period_s = autosave_period;
        c.resume_from = std::move(resume);
        call.out = std::move(out);
        call.progress = std::move(progress);
        return explore(call);
      },
      py::arg("world") = defaults.world, py::arg("robot") = defaults.robot, py::kw_only(),
      py::arg("storage") = "tiled", py::arg("seed") = py::int_(defaults.seed),
      py::arg("max_sim_time") = defaults.max_sim_time_s, py::arg("out") = py::none(),
      py::arg("strategy") = py::none(), py::arg("smooth_paths") = py::none(),
      py::arg("tour_close_looks") = py::none(), py::arg("early_decision") = py::none(),
      py::arg("lookahead") = py::none(), py::arg("two_way") = false,
      py::arg("tour_price_turns") = false, py::arg("perfect_localization") = false,
      py::arg("drift_seed") = py::none(), py::arg("drift_scale") = defaults.drift_scale,
      py::arg("conflict_sigmas") = defaults.options.fusion_conflict_sigmas,
      py::arg("g_max") = py::none(), py::arg("robot_radius") = py::none(),
      py::arg("approach_radius") = py::none(), py::arg("approach_wide_radius") = py::none(),
      py::arg("frontier_min_cells") = py::none(), py::arg("travel_min_cells") = py::none(),
      py::arg("local_only") = false, py::arg("start") = py::none(), py::arg("up") = "auto",
      py::arg("resolution") = defaults.options.resolution, py::arg("autosave_period") = 0.0,
      py::arg("resume") = py::none(), py::arg("progress") = py::none(),
      "Runs a simulated exploration mission, the one `burrow explore` runs with the same "
      "options, and returns its report (the content of report.json) as a dict: termination, "
      "sim_time_s, distance_m, coverage, efficiency, map (known_cells, checksum ...) and the "
      "rest (docs/exploration.md). Deterministic from the seed, wall-clock timings aside.\n\n"
      "world: a built-in world (demo_tunnel, entrance, network, outdoor) or a mesh file. robot: "
      "'wheeled' or 'hexapod'. storage: as ElevationMap's. seed: world, sensor noise and drift. "
      "max_sim_time: the time limit, simulated seconds. out: a folder for the mission's outputs "
      "(report.json, report.html, map.burrow, map.npy, map.png, trajectory.csv ...), created if "
      "missing; None: a temporary folder, removed afterwards. strategy: 'paper', 'nearest' or "
      "'tour'; None: 'tour', or 'paper' with local_only. smooth_paths, tour_close_looks, "
      "early_decision, lookahead, two_way, "
      "tour_price_turns, perfect_localization, "
      "drift_seed, drift_scale, conflict_sigmas (--fusion-conflict-sigmas), g_max, "
      "robot_radius, approach_radius, approach_wide_radius, frontier_min_cells, "
      "travel_min_cells, local_only, start ((x, y) or (x, y, yaw)), up (a mesh's up axis): as "
      "burrow explore's options of those names; None is the CLI's default. resolution: the "
      "map's cell size. autosave_period: wall-clock seconds between autosaves into out (0: "
      "none, the default; burrow explore's is 30). resume: a resume.json of an autosaved "
      "mission to continue. progress: called with a dict (sim_time_s, max_sim_time_s, "
      "coverage, distance_m, decisions, known_cells) every 2 s of simulated time.\n\n"
      "Runs without the GIL; Ctrl-C or an exception raised by progress stops the mission and "
      "is raised here. Raises ValueError for a bad option (unknown world, robot or strategy "
      "included) and OSError for a world file or folder that cannot be read or written.");
}

}  // namespace burrow::python
