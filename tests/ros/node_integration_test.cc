// burrow_node against a real ROS graph: a roscore on a free port of its own, the node, and
// `rosbag play` of a bag recorded by `burrow explore --record`; the node's saved map must be the
// offline map built from the same bag by `burrow map --bag` and by the library code
// (build_offline_map), cell by cell.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "burrow/io/map_file.h"
#include "burrow/ros/bridge/bag_cloud_source.h"
#include "burrow/ros/bridge/client.h"
#include "burrow/ros/node_save.h"
#include "burrow/ros/offline_map.h"
#include "temp_dir.h"

namespace burrow::ros {
namespace {

using Clock = std::chrono::steady_clock;

// A child process in its own process group, output to a log file; stopped (SIGINT, then SIGKILL
// after a grace period) when destroyed, so that a failing test leaves nothing running.
class Child {
 public:
  Child(std::vector<std::string> argv, const std::filesystem::path& log) : name_(argv.at(0)) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);
  }
  ~Child() { stop(); }
  // Sends `sig` to the child's process group.
  void signal(int sig) {
    if (pid_ > 0) ::kill(-pid_, sig);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // The exit status once it has exited, within `timeout`; nothing if still running.
  std::optional<int> wait_for(std::chrono::duration<double> timeout) {
    const auto end = Clock::now() + timeout;
    while (pid_ > 0) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (Clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }

  void stop() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGINT);
    if (!wait_for(std::chrono::seconds(10))) {
      ::kill(-pid_, SIGKILL);
      wait_for(std::chrono::seconds(10));
    }
  }

 private:
  std::string name_;
  pid_t pid_ = -1;
  int status_ = -1;
};

int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(s);
    return -1;
  }
  ::close(s);
  return ntohs(a.sin_port);
}

template <class F>
bool wait_until(F&& condition, std::chrono::duration<double> timeout) {
  const auto end = Clock::now() + timeout;
  while (!condition()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

std::map<std::pair<std::int32_t, std::int32_t>, map::Cell> cells_of(
    const std::filesystem::path& file) {
  std::map<std::pair<std::int32_t, std::int32_t>, map::Cell> out;
  io::map_file_detail::read_map_file(file).for_each_cell([&](map::CellIndex c, const map::Cell& v) {
    out[{c.i, c.j}] = v;
  });
  return out;
}

// The end of a log, for failure messages.
std::string tail(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return "\n--- " + log.filename().string() + ":\n" +
         (all.size() > 3000 ? all.substr(all.size() - 3000) : all);
}

// The number after "name " in the node's answer, -1 when absent.
std::int64_t counter(const std::string& message, const std::string& name) {
  const std::size_t at = message.find(" " + name + " ");
  if (at == std::string::npos) return -1;
  return std::strtoll(message.c_str() + at + name.size() + 2, nullptr, 10);
}

// Clouds the node has dealt with: mapped, or dropped or skipped for a reason it counts.
std::int64_t handled(const std::string& m) {
  return counter(m, "integrated") + counter(m, "dropped_without_tf") + counter(m, "rejected") +
         counter(m, "skipped_as_saved") + counter(m, "dropped_queue_full") +
         counter(m, "dropped_keep_every");
}

// Waits until the node has received `clouds` clouds and dealt with each (the answer of
// ~save_map, which saves what is mapped by then, in `last`).
bool node_received(std::int64_t clouds, std::string& last) {
  return wait_until(
      [&] {
        const auto r = call_trigger("/burrow_node/save_map", 10.0);
        if (r) last = r->message;
        return r && r->success && counter(last, "received") == clouds && handled(last) == clouds;
      },
      std::chrono::seconds(120));
}

// Records `seconds` of a demo_tunnel mission with `strategy` to `bag` (burrow explore --record).
bool record_bag(const std::filesystem::path& dir, int seconds, const std::filesystem::path& bag,
                const std::string& strategy = "tour") {
  Child explore(
      {BURROW_CLI, "explore", "--world", "demo_tunnel", "--max-sim-time", std::to_string(seconds),
       "--strategy", strategy, "--out", (dir / "mission").string(), "--record", bag.string()},
      dir / "explore.log");
  return explore.wait_for(std::chrono::seconds(240)) == 0;
}

// Plays the clouds and tf of `bag` at `rate` x real time, once the node subscribes; `paced`:
// no faster than the node maps (rosbag play --rate-control-topic on ~mapped, docs/ros.md).
bool play_bag(const std::filesystem::path& bag, int rate, const std::filesystem::path& log,
              bool paced = false) {
  std::vector<std::string> args = {
      "rosbag", "play", "-q", "--wait-for-subscribers", "-r", std::to_string(rate)};
  if (paced) {
    args.insert(args.end(),
                {"--rate-control-topic", "/burrow_node/mapped", "--rate-control-max-delay", "0.5"});
  }
  args.insert(args.end(), {"--topics", "/points", "/tf", "/tf_static", "--", bag.string()});
  Child play(args, log);
  return play.wait_for(std::chrono::seconds(180)) == 0;
}

using CellMap = std::map<std::pair<std::int32_t, std::int32_t>, map::Cell>;

// The cells of `expected` that `got` lacks or holds with other bits.
std::size_t differing_cells(const CellMap& expected, const CellMap& got) {
  std::size_t differ = 0;
  for (const auto& [c, v] : expected) {
    const auto it = got.find(c);
    if (it == got.end() || it->second.height != v.height || it->second.variance != v.variance) {
      ++differ;
    }
  }
  return differ;
}

TEST(NodeIntegration, ReplayedBagGivesTheOfflineMap) {
  TempDir dir;
  const auto bag = dir.path() / "mission.bag";
  ASSERT_TRUE(record_bag(dir.path(), 10, bag)) << "burrow explore --record failed";

  // The reference: the same bag mapped offline by `burrow map --bag`, as a user would (its
  // defaults are the node's: wheeled, tiled, 7.5 cm), and by the library's replay.
  {
    Child map({BURROW_CLI, "map", "--bag", bag.string(), "--out", (dir.path() / "cli").string()},
              dir.path() / "map.log");
    ASSERT_EQ(map.wait_for(std::chrono::seconds(240)), 0)
        << "burrow map --bag failed" << tail(dir.path() / "map.log");
  }
  NodeParams params;  // the node runs with its defaults too
  BagCloudSource source(bag);
  const OfflineMapResult offline = build_offline_map(params, source, dir.path() / "offline.burrow");
  ASSERT_EQ(source.dropped_without_tf(), 0);
  ASSERT_EQ(offline.clouds, source.clouds_in_bag());
  ASSERT_GT(offline.known_cells, 1000u);
  const auto from_cli = cells_of(dir.path() / "cli" / "map.burrow");
  ASSERT_EQ(from_cli.size(), offline.known_cells);

  const int port = free_port();
  ASSERT_GT(port, 0);
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", master.c_str(), 1);
  ::setenv("ROS_HOME", dir.path().c_str(), 1);
  ::setenv("ROS_LOG_DIR", (dir.path() / "log").c_str(), 1);
  Child roscore({"roscore", "-p", std::to_string(port)}, dir.path() / "roscore.log");
  init_client("burrow_node_integration_test");
  ASSERT_TRUE(wait_until([] { return master_is_up(); }, std::chrono::seconds(60)))
      << "roscore did not come up on " << master;

  const auto node_map = dir.path() / "node.burrow";
  Child node({BURROW_NODE, "_save_path:=" + node_map.string()}, dir.path() / "node.log");
  // The service is advertised after the subscriptions: once it answers, the node listens.
  const auto first = call_trigger("/burrow_node/save_map", 60.0);
  ASSERT_TRUE(first.has_value()) << "burrow_node did not come up" << tail(dir.path() / "node.log");
  EXPECT_EQ(counter(first->message, "received"), 0) << first->message;

  {
    // Every message, in order: the node's queue holds the whole bag, play waits for the node's
    // subscriptions, and plays at twice real time (the node keeps up; nothing is dropped
    // on the way even if it did not).
    ASSERT_TRUE(play_bag(bag, 2, dir.path() / "play.log"))
        << "rosbag play failed" << tail(dir.path() / "play.log");
  }
  std::string last;
  ASSERT_TRUE(node_received(offline.clouds, last))
      << "the node did not receive and map every cloud: " << last << tail(dir.path() / "node.log")
      << tail(dir.path() / "play.log");
  EXPECT_EQ(counter(last, "integrated"), offline.clouds) << last;
  EXPECT_EQ(counter(last, "dropped_without_tf"), 0) << last;
  EXPECT_EQ(counter(last, "rejected"), 0) << last;
  shutdown_client();

  const auto expected = cells_of(dir.path() / "offline.burrow");
  const auto got = cells_of(node_map);
  EXPECT_EQ(got.size(), offline.known_cells);
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_EQ(got.size(), from_cli.size());
  EXPECT_EQ(differing_cells(expected, got), 0u);
  EXPECT_EQ(differing_cells(from_cli, got), 0u) << "the node's map differs from `burrow map --bag`";
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(offline.checksum));
  EXPECT_NE(last.find(std::string("checksum ") + hex), std::string::npos) << last;
}

// A roscore on a free port of its own, for one test, with this process as its client.
class RosMaster {
 public:
  explicit RosMaster(const std::filesystem::path& dir) {
    const int port = free_port();
    if (port <= 0) throw std::runtime_error("no free port");
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    ::setenv("ROS_HOME", dir.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (dir / "log").c_str(), 1);
    roscore_.emplace(std::vector<std::string>{"roscore", "-p", std::to_string(port)},
                     dir / "roscore.log");
    init_client("burrow_node_integration_test");
  }
  bool up() {
    return wait_until([] { return master_is_up(); }, std::chrono::seconds(60));
  }
  const std::string& uri() const { return uri_; }

 private:
  std::string uri_;
  std::optional<Child> roscore_;
};

std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(NodeIntegration, AKilledNodeResumesItsAutosaveAndSavesAtShutdown) {
  TempDir dir;
  const auto bag = dir.path() / "mission.bag";
  ASSERT_TRUE(record_bag(dir.path(), 20, bag)) << "burrow explore --record failed";
  NodeParams params;
  BagCloudSource source(bag);
  const OfflineMapResult offline = build_offline_map(params, source, dir.path() / "offline.burrow");
  ASSERT_GT(offline.clouds, 50);
  const auto expected = cells_of(dir.path() / "offline.burrow");

  RosMaster master(dir.path());
  ASSERT_TRUE(master.up()) << "roscore did not come up on " << master.uri();
  const auto save = dir.path() / "node.burrow";
  const std::vector<std::string> play_all = {
      "rosbag",     "play", "-q",        "--wait-for-subscribers", "--topics", "/points", "/tf",
      "/tf_static", "--",   bag.string()};

  // First life: autosaves every second while the bag plays at real time, killed (SIGKILL: no
  // shutdown save) half way.
  {
    Child node({BURROW_NODE, "_save_path:=" + save.string(), "_autosave_period:=1.0"},
               dir.path() / "node1.log");
    ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
        << "burrow_node did not come up" << tail(dir.path() / "node1.log");
    std::vector<std::string> play = play_all;
    play.insert(play.begin() + 3, {"-r", "1"});
    Child player(play, dir.path() / "play1.log");
    // Until an autosave holds some of the bag's clouds.
    const bool saved = wait_until(
        [&] {
          try {
            const auto s = find_save(save);
            return s && s->state.clouds >= offline.clouds / 4;
          } catch (const std::exception&) {
            return false;  // a save being rotated
          }
        },
        std::chrono::seconds(120));
    ASSERT_TRUE(saved) << "no autosave" << tail(dir.path() / "node1.log");
    node.signal(SIGKILL);
    ASSERT_TRUE(node.wait_for(std::chrono::seconds(10)).has_value());
    player.signal(SIGINT);
  }
  const auto autosaved = find_save(save);
  ASSERT_TRUE(autosaved.has_value());
  const std::int64_t held = autosaved->state.clouds;
  ASSERT_GT(held, 0);
  ASSERT_LT(held, offline.clouds) << "killed after the whole bag: nothing left to resume";
  const auto autosaved_cells = cells_of(autosaved->files.map);
  EXPECT_EQ(autosaved_cells.size(), autosaved->state.known_cells);

  // Second life: resumed, the whole bag played again; the clouds the save holds are skipped,
  // the others mapped into it. Stopped with SIGTERM: the shutdown save.
  {
    Child node({BURROW_NODE, "_save_path:=" + save.string(), "_resume:=true"},
               dir.path() / "node2.log");
    ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
        << "burrow_node did not come up" << tail(dir.path() / "node2.log");
    ASSERT_TRUE(play_bag(bag, 4, dir.path() / "play2.log"))
        << "rosbag play failed" << tail(dir.path() / "play2.log");
    std::string last;
    ASSERT_TRUE(node_received(offline.clouds, last))
        << last << tail(dir.path() / "node2.log") << tail(dir.path() / "play2.log");
    EXPECT_EQ(counter(last, "skipped_as_saved"), held) << last;
    EXPECT_EQ(counter(last, "integrated"), offline.clouds - held) << last;
    EXPECT_EQ(counter(last, "dropped_without_tf"), 0) << last;
    node.signal(SIGTERM);
    ASSERT_EQ(node.wait_for(std::chrono::seconds(60)), 0) << tail(dir.path() / "node2.log");
  }
  EXPECT_NE(file_text(dir.path() / "node2.log").find("shutdown: saved"), std::string::npos)
      << tail(dir.path() / "node2.log");
  const auto final_save = check_save(current_save(save));
  ASSERT_TRUE(final_save.has_value());
  EXPECT_EQ(final_save->state.clouds, offline.clouds);
  EXPECT_EQ(final_save->state.content_checksum, offline.checksum);
  const auto got = cells_of(save);
  // Every cell the autosave held is in the final map, and the final map is the bag's map, cell
  // for cell: the clouds after the autosave were not lost, and none was fused twice.
  std::size_t missing = 0;
  for (const auto& [c, v] : autosaved_cells) missing += got.count(c) == 0 ? 1 : 0;
  EXPECT_EQ(missing, 0u);
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_EQ(differing_cells(expected, got), 0u);

  // Third life: resumed and stopped with SIGINT at once: the shutdown save loads back bit for
  // bit.
  const std::string before = file_text(save);
  {
    Child node({BURROW_NODE, "_save_path:=" + save.string(), "_resume:=true"},
               dir.path() / "node3.log");
    ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
        << "burrow_node did not come up" << tail(dir.path() / "node3.log");
    node.signal(SIGINT);
    ASSERT_EQ(node.wait_for(std::chrono::seconds(60)), 0) << tail(dir.path() / "node3.log");
  }
  EXPECT_NE(file_text(dir.path() / "node3.log").find("shutdown: saved"), std::string::npos)
      << tail(dir.path() / "node3.log");
  EXPECT_EQ(file_text(save), before);
  shutdown_client();
}

// The elevation-tile messages (docs/ros.md): x, y, z, variance float32, tile_i, tile_j int32;
// tiles of kTileCells cells.
constexpr std::size_t kTileCells = 32 * 32;
struct TileCell {
  float x, y, height, variance;
  std::int32_t ti, tj;
};
std::vector<TileCell> tile_cells(const ReceivedCloud& m) {
  EXPECT_EQ(m.fields, (std::vector<std::string>{"x", "y", "z", "variance", "tile_i", "tile_j"}));
  EXPECT_EQ(m.point_step, 24u);
  std::vector<TileCell> out(m.width);
  for (std::uint32_t k = 0; k < m.width; ++k) {
    const std::uint8_t* p = m.data.data() + std::size_t{24} * k;
    std::memcpy(&out[k].x, p, 4);
    std::memcpy(&out[k].y, p + 4, 4);
    std::memcpy(&out[k].height, p + 8, 4);
    std::memcpy(&out[k].variance, p + 12, 4);
    std::memcpy(&out[k].ti, p + 16, 4);
    std::memcpy(&out[k].tj, p + 20, 4);
  }
  return out;
}

// A subscriber's map: each message replaces the tiles it carries.
using TileStore = std::map<std::pair<std::int32_t, std::int32_t>, std::vector<TileCell>>;
void receive_tiles(TileStore& store, const ReceivedCloud& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<TileCell>> tiles;
  for (const TileCell& c : tile_cells(m)) tiles[{c.ti, c.tj}].push_back(c);
  for (auto& [id, cells] : tiles) store[id] = std::move(cells);
}

CellMap cells_of(const TileStore& store, double resolution) {
  CellMap out;
  for (const auto& [id, cells] : store) {
    for (const TileCell& c : cells) {
      const auto i = static_cast<std::int32_t>(std::floor(c.x / resolution));
      const auto j = static_cast<std::int32_t>(std::floor(c.y / resolution));
      out[{i, j}] = map::Cell{c.height, c.variance};
    }
  }
  return out;
}

TEST(NodeIntegration, ElevationTilesAndTheSnapshotRebuildTheNodesMap) {
  TempDir dir;
  const auto bag = dir.path() / "mission.bag";
  // The whole demo mission with the paper's rule (it ends at about 200 s): the map grows
  // several times over after the first minute (the tour's has most of its cells by then).
  ASSERT_TRUE(record_bag(dir.path(), 300, bag, "paper")) << "burrow explore --record failed";
  BagCloudSource source(bag);
  const std::int64_t clouds = source.clouds_in_bag();
  RosMaster master(dir.path());
  ASSERT_TRUE(master.up()) << "roscore did not come up on " << master.uri();
  const auto node_map = dir.path() / "node.burrow";
  Child node({BURROW_NODE, "_save_path:=" + node_map.string(), "_elevation_every:=1"},
             dir.path() / "node.log");
  ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
      << "burrow_node did not come up" << tail(dir.path() / "node.log");
  CloudRecorder tiles("/burrow_node/elevation_tiles");
  CloudRecorder window("/burrow_node/elevation");
  ASSERT_TRUE(wait_until([&] { return tiles.connected() && window.connected(); },
                         std::chrono::seconds(30)));
  ASSERT_TRUE(play_bag(bag, 10, dir.path() / "play.log", true))
      << "rosbag play failed" << tail(dir.path() / "play.log");
  std::string last;
  ASSERT_TRUE(node_received(clouds, last)) << last << tail(dir.path() / "node.log");
  // One tiles message per cloud, none lost (a queue of 100: the tiles are what rebuilds the
  // map); the last ones may still be in flight. ~elevation is the latest window (a queue of
  // one, latched, as a display wants it): a subscriber slower than the node under load misses
  // the ones overwritten before they were sent, never the last.
  ASSERT_TRUE(wait_until(
      [&] {
        return tiles.received().size() == static_cast<std::size_t>(clouds) &&
               !window.received().empty();
      },
      std::chrono::seconds(30)))
      << tiles.received().size() << " tile and " << window.received().size()
      << " window messages for " << clouds << " clouds";
  const auto snapshot = call_trigger("/burrow_node/elevation_snapshot", 10.0);
  ASSERT_TRUE(snapshot && snapshot->success);
  CloudRecorder full("/burrow_node/elevation_map");  // latched: the snapshot arrives
  ASSERT_TRUE(wait_until([&] { return !full.received().empty(); }, std::chrono::seconds(30)));

  const double resolution = NodeParams{}.resolution;
  TileStore from_tiles, from_snapshot;
  for (const ReceivedCloud& m : tiles.received()) receive_tiles(from_tiles, m);
  receive_tiles(from_snapshot, full.received().back());
  const CellMap saved = cells_of(node_map);
  ASSERT_GT(saved.size(), 1000u);
  const CellMap rebuilt = cells_of(from_tiles, resolution);
  const CellMap snap = cells_of(from_snapshot, resolution);
  EXPECT_EQ(rebuilt.size(), saved.size());
  EXPECT_EQ(snap.size(), saved.size());
  EXPECT_EQ(differing_cells(saved, rebuilt), 0u);
  EXPECT_EQ(differing_cells(saved, snap), 0u);
  EXPECT_NE(snapshot->message.find(std::to_string(saved.size()) + " cells"), std::string::npos)
      << snapshot->message;
  // ~elevation carries the window's cells: each message at most the window's.
  const double window_cells = std::pow(2.0 * 12.0 / resolution + 1.0, 2.0);
  EXPECT_LE(window.received().size(), static_cast<std::size_t>(clouds));
  EXPECT_GT(window.received().size(), static_cast<std::size_t>(clouds) / 2);
  for (const ReceivedCloud& m : window.received()) EXPECT_LE(m.width, window_cells);
  // What the tiles carry stays flat while the map grows: the last minute of the bag against
  // the first (10 clouds a second, one message each). A message holds the tiles one cloud
  // reaches, each with its known cells (at most 32 x 32): bounded by the sensor, not the map.
  const std::vector<ReceivedCloud> t = tiles.received();
  const std::size_t n = 600;
  ASSERT_GT(t.size(), 2 * n);
  const auto tiles_per_message = [&](std::size_t from, std::size_t to) {
    double sum = 0.0;
    for (std::size_t k = from; k < to; ++k) {
      std::set<std::pair<std::int32_t, std::int32_t>> ids;
      for (const TileCell& c : tile_cells(t[k])) ids.insert({c.ti, c.tj});
      EXPECT_LE(t[k].width, ids.size() * kTileCells) << k;
      sum += static_cast<double>(ids.size());
    }
    return sum / static_cast<double>(to - from);
  };
  TileStore early;
  for (std::size_t k = 0; k < n; ++k) receive_tiles(early, t[k]);
  const std::size_t early_cells = cells_of(early, resolution).size();
  ASSERT_GT(saved.size(), 2 * early_cells) << "the map did not grow enough to tell";
  const double first = tiles_per_message(0, n), final = tiles_per_message(t.size() - n, t.size());
  EXPECT_LE(final, 1.25 * first) << "tiles per message: first " << first << ", last " << final
                                 << "; known cells " << early_cells << " -> " << saved.size();
  shutdown_client();
}

TEST(NodeIntegration, FastReplaysArePacedOrCountedNeverLostSilently) {
  TempDir dir;
  const auto bag = dir.path() / "mission.bag";
  ASSERT_TRUE(record_bag(dir.path(), 10, bag)) << "burrow explore --record failed";
  NodeParams params;
  BagCloudSource source(bag);
  const OfflineMapResult offline = build_offline_map(params, source, dir.path() / "offline.burrow");
  const CellMap expected = cells_of(dir.path() / "offline.burrow");
  RosMaster master(dir.path());
  ASSERT_TRUE(master.up()) << "roscore did not come up on " << master.uri();

  // Paced by ~mapped at 10x and 50x real time: nothing dropped, the offline map cell for cell.
  for (const int rate : {10, 50}) {
    const std::string tag = "paced" + std::to_string(rate);
    const auto node_map = dir.path() / (tag + ".burrow");
    const auto log = dir.path() / (tag + ".log");
    Child node({BURROW_NODE, "_save_path:=" + node_map.string(), "_autosave_period:=0"}, log);
    ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
        << "burrow_node did not come up" << tail(log);
    ASSERT_TRUE(play_bag(bag, rate, dir.path() / (tag + "_play.log"), true))
        << tail(dir.path() / (tag + "_play.log"));
    std::string last;
    ASSERT_TRUE(node_received(offline.clouds, last)) << last << tail(log);
    EXPECT_EQ(counter(last, "integrated"), offline.clouds) << rate << "x: " << last;
    EXPECT_EQ(differing_cells(expected, cells_of(node_map)), 0u) << rate << "x";
    const auto diagnostics = wait_for_diagnostics("mapping", 10.0);
    ASSERT_TRUE(diagnostics.has_value()) << "no /diagnostics from burrow_node";
    std::map<std::string, std::string> kv(diagnostics->begin(), diagnostics->end());
    for (const char* key : {"received", "integrated", "dropped_queue_full", "dropped_keep_every",
                            "dropped_without_tf", "queue_depth", "latency_mean_ms",
                            "latency_p95_ms", "last_autosave", "known_cells", "memory_bytes"}) {
      EXPECT_EQ(kv.count(key), 1u) << key;
    }
    EXPECT_EQ(kv["received"], std::to_string(offline.clouds));
    EXPECT_EQ(kv["known_cells"], std::to_string(offline.known_cells));
    node.signal(SIGINT);
    EXPECT_EQ(node.wait_for(std::chrono::seconds(60)), 0) << tail(log);
  }

  // Unpaced at 50x into a queue of 2, with each policy: whatever is dropped is counted.
  for (const std::string policy : {"drop_oldest", "keep_every"}) {
    const auto log = dir.path() / (policy + ".log");
    Child node({BURROW_NODE, "_save_path:=" + (dir.path() / (policy + ".burrow")).string(),
                "_autosave_period:=0", "_queue_size:=2", "_overflow:=" + policy},
               log);
    ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
        << "burrow_node did not come up" << tail(log);
    ASSERT_TRUE(play_bag(bag, 50, dir.path() / (policy + "_play.log")));
    std::string last;
    ASSERT_TRUE(node_received(offline.clouds, last)) << policy << ": " << last << tail(log);
    EXPECT_EQ(counter(last, "integrated") + counter(last, "dropped_queue_full") +
                  counter(last, "dropped_keep_every"),
              offline.clouds)
        << policy << ": " << last;
    if (policy == "drop_oldest") {
      EXPECT_EQ(counter(last, "dropped_keep_every"), 0) << last;
    }
    node.signal(SIGINT);
    EXPECT_EQ(node.wait_for(std::chrono::seconds(60)), 0) << tail(log);
  }
  shutdown_client();
}

TEST(NodeIntegration, ExplorationOverRosCoversTheDemoTunnelAsTheMissionDoes) {
  TempDir dir;
  // The in-process mission, the reference.
  {
    Child explore({BURROW_CLI, "explore", "--world", "demo_tunnel", "--seed", "1", "--out",
                   (dir.path() / "mission").string()},
                  dir.path() / "explore.log");
    ASSERT_EQ(explore.wait_for(std::chrono::seconds(240)), 0) << tail(dir.path() / "explore.log");
  }
  const nlohmann::json mission =
      nlohmann::json::parse(file_text(dir.path() / "mission" / "report.json"));
  RosMaster master(dir.path());
  ASSERT_TRUE(master.up()) << "roscore did not come up on " << master.uri();
  set_param("/use_sim_time", true);  // the nodes run on the simulator's /clock
  Child node({BURROW_NODE, "_mode:=exploration", "_autosave_period:=0",
              "_save_path:=" + (dir.path() / "node.burrow").string()},
             dir.path() / "node.log");
  ASSERT_TRUE(call_trigger("/burrow_node/save_map", 60.0).has_value())
      << "burrow_node did not come up" << tail(dir.path() / "node.log");
  Child simulator({BURROW_SIM_NODE, "_world:=demo_tunnel", "_seed:=1",
                   "_out:=" + (dir.path() / "sim").string()},
                  dir.path() / "sim.log");
  ASSERT_EQ(simulator.wait_for(std::chrono::seconds(600)), 0)
      << tail(dir.path() / "sim.log") << tail(dir.path() / "node.log");
  const nlohmann::json sim = nlohmann::json::parse(file_text(dir.path() / "sim" / "report.json"));
  EXPECT_EQ(sim.at("termination"), "no_reachable_goal") << sim.dump();
  EXPECT_EQ(sim.at("node_state"), "finished: no_reachable_goal") << sim.dump();
  EXPECT_GE(sim.at("coverage").get<double>(), 0.99) << sim.dump();
  EXPECT_NEAR(sim.at("coverage").get<double>(), mission.at("coverage").get<double>(), 0.01)
      << sim.dump();
  EXPECT_EQ(mission.at("termination"), "no_reachable_goal");
  shutdown_client();
}

}  // namespace
}  // namespace burrow::ros
