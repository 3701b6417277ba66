// scripts/paper-results as a user runs it: the page holds the run's results.md verbatim, the
// command that produced it and the replay checksum of its checksums.csv; bad input writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CommandResult run_script(const std::string& args) {
  CommandResult r =
      run_command(std::string("python3 ") + BURROW_SOURCE_DIR + "/scripts/paper-results " + args);
  r.out += r.err;
  return r;
}

TEST(PaperResultsScript, ThePageHoldsTheRunsResultsAndTheCommand) {
  const fs::path dir = fs::temp_directory_path() / "burrow_paper_results_script";
  fs::remove_all(dir);
  const fs::path out = dir / "run";
  const fs::path page = dir / "page.md";
  const CommandResult r = run_script(std::string("--quick --burrow ") + BURROW_CLI + " --out " +
                                     out.string() + " --doc " + page.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string text = read_text(page);
  const std::string results = read_text(out / "results.md");
  ASSERT_FALSE(results.empty());
  EXPECT_NE(text.find(results), std::string::npos) << "results.md is not in the page verbatim";
  // The command as run (the out folder is shown relative to the repository when it lies beside
  // it, so only its last part is checked).
  const auto command = text.find("bench paper --out ");
  ASSERT_NE(command, std::string::npos);
  EXPECT_NE(text.find("/run --quick", command), std::string::npos) << text.substr(command, 200);
  // The replay checksum the script reports is the one every storage wrote.
  std::ifstream csv(out / "checksums.csv");
  std::string line, replay;
  while (std::getline(csv, line)) {
    if (line.rfind("replay,", 0) == 0) {
      const std::string checksum = line.substr(line.find(',', 7) + 1, 16);
      if (replay.empty()) replay = checksum;
      EXPECT_EQ(checksum, replay) << line;
    }
  }
  ASSERT_EQ(replay.size(), 16u);
  EXPECT_NE(r.out.find("replay checksum " + replay), std::string::npos) << r.out;
  EXPECT_NE(text.find(replay), std::string::npos);
  fs::remove_all(dir);
}

TEST(PaperResultsScript, NoBinaryIsAUsageErrorAndWritesNoPage) {
  const fs::path dir = fs::temp_directory_path() / "burrow_paper_results_script_bad";
  fs::remove_all(dir);
  const CommandResult r =
      run_script("--burrow " + (dir / "no-such-burrow").string() + " --quick --out " +
                 (dir / "run").string() + " --doc " + (dir / "page.md").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no burrow binary"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "page.md"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace burrow::testing
