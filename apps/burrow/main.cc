// burrow: the command-line front end. Thin: parses options and calls the libraries.
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"burrow: 2.5D elevation mapping and frontier exploration for tunnels", "burrow"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "burrow 0.1.0");
  burrow::cli::add_bench_command(app);
  burrow::cli::add_explore_command(app);
  burrow::cli::add_soak_command(app);
  burrow::cli::add_costmap_command(app);
  burrow::cli::add_plan_command(app);
  burrow::cli::add_map_command(app);
  burrow::cli::add_info_command(app);
  burrow::cli::add_export_command(app);
  burrow::cli::add_bound_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Unknown options, missing or malformed values: message, usage, exit code 2.
    std::cerr << "burrow: " << e.what() << "\n\n" << app.help() << std::flush;
    return 2;
  } catch (const burrow::cli::UserError& e) {
    std::cerr << "burrow: " << e.what() << std::endl;
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "burrow: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "burrow: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
