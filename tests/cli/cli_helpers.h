#pragma once

// Runs the burrow binary as a user would and captures what it prints.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

namespace burrow::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string slurp(const std::filesystem::path& p) {
  std::string s;
  if (FILE* f = std::fopen(p.c_str(), "rb")) {
    std::array<char, 65536> buf;
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;)
      s.append(buf.data(), n);
    std::fclose(f);
  }
  return s;
}

// Runs a shell command line with no input, capturing its stdout and stderr.
inline CommandResult run_command(const std::string& command_line) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto out = dir / ("burrow_out_" + std::to_string(::getpid()));
  const auto err = dir / ("burrow_err_" + std::to_string(::getpid()));
  const std::string cmd = command_line + " >" + out.string() + " 2>" + err.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// `args` is appended to the binary's path as shell words (tests pass simple arguments).
inline CommandResult run_burrow(const std::string& args) {
  return run_command(std::string(BURROW_CLI) + " " + args);
}

// The folders fresh_dir made in this test program. They are removed when the program exits
// with every test passed, so that `make test` leaves nothing in the temporary directory (a
// targets test's folder holds missions of some hundred MB); a failed test's folders stay, for
// the user to look into.
class FreshDirs {
 public:
  FreshDirs() = default;
  FreshDirs(const FreshDirs&) = delete;
  FreshDirs& operator=(const FreshDirs&) = delete;
  ~FreshDirs() {
    // The UnitTest singleton is never destroyed, so it can be asked during static destruction.
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    for (const auto& d : dirs_) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
  void add(const std::filesystem::path& d) { dirs_.push_back(d); }

 private:
  std::vector<std::filesystem::path> dirs_;
};

inline FreshDirs& fresh_dirs() {
  static FreshDirs dirs;
  return dirs;
}

// A fresh empty folder under the temporary directory, removed at exit when every test passed.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("burrow_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  fresh_dirs().add(d);
  return d;
}

// A JSON file the CLI wrote (report.json, results).
inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace burrow::testing
