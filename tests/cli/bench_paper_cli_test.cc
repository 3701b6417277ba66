// `burrow bench paper --quick`: every table has every row and column with finite positive
// values, the tables agree with each other, and every storage built the same map.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "burrow/io/png_image.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

using Row = std::vector<std::string>;

// A CSV without quoting (the benchmark writes none): header and rows.
struct Csv {
  Row header;
  std::vector<Row> rows;
};

Csv read_csv(const std::filesystem::path& p) {
  Csv csv;
  std::stringstream in(slurp(p));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    Row r;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) r.push_back(f);
    if (csv.header.empty()) {
      csv.header = r;
    } else {
      csv.rows.push_back(r);
    }
  }
  return csv;
}

double positive_number(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  EXPECT_EQ(used, s.size()) << what << ": '" << s << "'";
  EXPECT_TRUE(std::isfinite(v)) << what;
  EXPECT_GT(v, 0.0) << what;
  return v;
}

void check_table1(const std::filesystem::path& dir) {
  const Csv t = read_csv(dir / "table1.csv");
  ASSERT_EQ(t.header, (Row{"process", "storage", "mean_ms", "p95_ms", "max_ms"}));
  std::map<std::pair<std::string, std::string>, std::vector<double>> cell;
  for (const auto& r : t.rows) {
    ASSERT_EQ(r.size(), 5u);
    const std::string what = r[0] + "/" + r[1];
    const double mean = positive_number(r[2], what + " mean");
    const double p95 = positive_number(r[3], what + " p95");
    const double max = positive_number(r[4], what + " max");
    EXPECT_LE(p95, max + 1e-6) << what;
    EXPECT_LE(mean, max + 1e-6) << what;
    EXPECT_TRUE(cell.emplace(std::pair{r[0], r[1]}, std::vector{mean, p95, max}).second)
        << "duplicate row " << what;
  }
  const std::vector<std::string> steps = {"cache_update", "traversability", "growing",
                                          "cost_map",     "frontiers",      "insert"};
  for (const char* s : {"quadtree", "cached_quadtree", "grid", "tiled"}) {
    double sum = 0.0;
    double largest_max = 0.0;
    for (const auto& p : steps) {
      ASSERT_TRUE(cell.count({p, s})) << p << "/" << s;
      sum += cell[{p, s}][0];
      largest_max = std::max(largest_max, cell[{p, s}][2]);
    }
    ASSERT_TRUE(cell.count({"total", s})) << s;
    const std::vector<double>& total = cell[{"total", s}];
    // The total is the per-cloud sum of the steps: its mean is the sum of their means, and its
    // maximum is at least the largest maximum of any step.
    EXPECT_NEAR(total[0], sum, 1e-5) << s;
    EXPECT_GE(total[2], largest_max - 1e-6) << s;
  }
  EXPECT_TRUE(cell.count({"insert", "octomap"}));
  EXPECT_EQ(t.rows.size(), 7u * 4u + 1u);
}

void check_table2(const std::filesystem::path& dir) {
  const Csv t = read_csv(dir / "table2.csv");
  ASSERT_EQ(t.header, (Row{"storage", "cpu_percent"}));
  std::set<std::string> seen;
  for (const auto& r : t.rows) {
    ASSERT_EQ(r.size(), 2u);
    positive_number(r[1], r[0]);
    seen.insert(r[0]);
  }
  EXPECT_EQ(seen, (std::set<std::string>{"quadtree", "cached_quadtree", "grid", "tiled"}));
}

void check_table3(const std::filesystem::path& dir) {
  const Csv t = read_csv(dir / "table3.csv");
  ASSERT_EQ(t.header, (Row{"world", "representation", "bytes_per_cell", "total_mb"}));
  // Known cells of the entrance fill, from the checksums (every exact storage has the same).
  std::size_t known = 0;
  for (const auto& r : read_csv(dir / "checksums.csv").rows) {
    if (r[0] == "entrance") known = std::stoul(r[3]);
  }
  ASSERT_GT(known, 10000u);
  std::set<std::string> seen;
  for (const auto& r : t.rows) {
    ASSERT_EQ(r.size(), 4u);
    EXPECT_EQ(r[0], "entrance");  // --quick: the entrance alone
    const double per_cell = positive_number(r[2], r[1] + " B/cell");
    const double mb = positive_number(r[3], r[1] + " MB");
    EXPECT_NEAR(per_cell * static_cast<double>(known) / 1e6, mb, 1e-3 * mb) << r[1];
    seen.insert(r[1]);
  }
  EXPECT_EQ(seen, (std::set<std::string>{"grid", "quadtree", "cached_quadtree", "tiled",
                                         "tiled_quantised", "octomap"}));
}

void check_checksums(const std::filesystem::path& dir) {
  const Csv c = read_csv(dir / "checksums.csv");
  ASSERT_EQ(c.header, (Row{"part", "storage", "checksum", "known_cells"}));
  std::map<std::string, std::set<std::string>> storages, checksums, known;
  for (const auto& r : c.rows) {
    ASSERT_EQ(r.size(), 4u);
    EXPECT_EQ(r[2].size(), 16u) << r[0] << "/" << r[1];
    storages[r[0]].insert(r[1]);
    checksums[r[0]].insert(r[2]);
    known[r[0]].insert(r[3]);
    EXPECT_GT(std::stoul(r[3]), 0u);
  }
  const std::set<std::string> all = {"quadtree", "cached_quadtree", "grid", "tiled"};
  EXPECT_EQ(storages["replay"], all);
  EXPECT_EQ(storages["entrance"], all);
  for (const char* part : {"replay", "entrance"}) {
    EXPECT_EQ(checksums[part].size(), 1u) << part << ": the storages' maps differ";
    EXPECT_EQ(known[part].size(), 1u) << part;
  }
}

void check_files(const std::filesystem::path& dir) {
  // --quick records 40 clouds of at least the paper's 60 000 points.
  const Csv rec = read_csv(dir / "recording.csv");
  ASSERT_EQ(rec.rows.size(), 40u);
  for (const auto& r : rec.rows) {
    ASSERT_EQ(r.size(), rec.header.size());
    EXPECT_GT(std::stoul(r[23]), 60000u) << "cloud " << r[0];
  }
  const std::string md = slurp(dir / "results.md");
  for (const char* s :
       {"Table 1", "Table 2", "Table 3", "Machine:", "76.1", "32.0", "58.0", "Targets", "cores"}) {
    EXPECT_NE(md.find(s), std::string::npos) << s;
  }
  for (const char* png : {"table1.png", "table3.png"}) {
    const io::RgbImage img = io::read_png_rgb(dir / png);
    EXPECT_GT(img.width(), 100) << png;
    // Not blank: the bars are coloured.
    bool coloured = false;
    for (int y = 0; y < img.height() && !coloured; ++y) {
      for (int x = 0; x < img.width() && !coloured; ++x) {
        const io::Rgb p = img.at(x, y);
        coloured = !(p.r == p.g && p.g == p.b);
      }
    }
    EXPECT_TRUE(coloured) << png;
  }
}

// One run of the command (ctest runs each test in its own process: one test, one run).
TEST(BenchPaperCli, QuickRunWritesCompleteConsistentTables) {
  const auto dir = fresh_dir("bench_paper");
  const auto r = run_burrow("bench paper --quick --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    SCOPED_TRACE("table1.csv");
    check_table1(dir);
  }
  {
    SCOPED_TRACE("table2.csv");
    check_table2(dir);
  }
  {
    SCOPED_TRACE("table3.csv");
    check_table3(dir);
  }
  {
    SCOPED_TRACE("checksums.csv");
    check_checksums(dir);
  }
  {
    SCOPED_TRACE("recording, results.md, plots");
    check_files(dir);
  }
  std::filesystem::remove_all(dir);
}

TEST(BenchPaperCliUsage, MissingOutOrBadWorldIsAUsageError) {
  EXPECT_EQ(run_burrow("bench paper --quick").exit_code, 2);
  const auto dir = fresh_dir("bench_paper_bad");
  const auto r = run_burrow("bench paper --quick --memory-worlds nowhere --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace burrow::testing
