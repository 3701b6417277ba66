// Runs a short simulated exploration mission from code and reads its report: the simulator,
// the mapping, the explorer and the path follower as a library.
// Usage: small_mission OUT_DIR [SIM_SECONDS]
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "burrow/mission/mission.h"

int main(int argc, char** argv) try {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: small_mission OUT_DIR [SIM_SECONDS]\n");
    return 2;
  }
  burrow::mission::MissionConfig config;  // demo_tunnel, the wheeled robot, seed 1
  config.options.strategy = burrow::explore::Strategy::kTour;
  config.max_sim_time_s = argc == 3 ? std::atof(argv[2]) : 120.0;
  const burrow::mission::MissionResult result =
      burrow::mission::run_mission(config, argv[1], [](const burrow::mission::MissionProgress& p) {
        std::fprintf(stderr, "\r%.0f s, coverage %.3f", p.sim_time_s, p.coverage);
      });
  const auto& r = result.report;
  std::printf("\n%s after %.0f s: coverage %.3f, %.1f m driven, map checksum %s\n",
              r["termination"].get<std::string>().c_str(), r["sim_time_s"].get<double>(),
              r["coverage"].get<double>(), r["distance_m"].get<double>(),
              r["map"]["checksum"].get<std::string>().c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "small_mission: %s\n", e.what());
  return 1;
}
