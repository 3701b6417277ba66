#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "burrow/io/png_image.h"
#include "burrow/report/report_html.h"

namespace burrow::report {
namespace {

using nlohmann::json;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(::testing::TempDir()) /
            (std::string("burrow_report_") + info->name() + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::uint8_t> read_binary(const std::filesystem::path& p) {
  const std::string s = read_text(p);
  return {s.begin(), s.end()};
}

std::size_t count_of(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1))
    ++n;
  return n;
}

// A mission as `burrow explore` reports it; the curve rises like 1 - exp(-t / 150).
json sample_report(int curve_points = 50) {
  json r;
  r["world"] = "network";
  r["robot"] = "wheeled";
  r["storage"] = "tiled";
  r["seed"] = 42;
  r["termination"] = "no_reachable_goal";
  r["sim_time_s"] = 754.2;
  r["wall_time_s"] = 48.3;
  r["distance_m"] = 1234.5;
  r["explored_area_m2"] = 3210.4;
  r["reachable_area_m2"] = 3231.6;
  r["coverage"] = 0.9934;
  r["local_budget_hits"] = 7;
  r["map"] = {{"known_cells", 1234567},
              {"memory_bytes", 10485760},
              {"bytes_per_known_cell", 8.49},
              {"checksum", 0x123456789abcdef0ULL}};
  r["steps"] = {
      {"insert", {{"mean_ms", 1.25}, {"p95_ms", 2.5}, {"max_ms", 9.75}, {"count", 3771}}},
      {"traversability", {{"mean_ms", 4.5}, {"p95_ms", 6.0}, {"max_ms", 7.0}, {"count", 3771}}},
      {"planning", {{"mean_ms", 30.0}, {"p95_ms", 55.0}, {"max_ms", 140.0}, {"count", 95}}},
      {"frontiers", {{"mean_ms", 0.042}, {"p95_ms", 0.08}, {"max_ms", 0.3}, {"count", 3771}}},
  };
  json curve = json::array();
  for (int k = 0; k < curve_points; ++k) {
    const double t = 754.2 * k / (curve_points - 1);
    curve.push_back({t, 0.9934 * (1.0 - std::exp(-t / 150.0)) / (1.0 - std::exp(-754.2 / 150.0))});
  }
  r["coverage_curve"] = curve;
  return r;
}

// A map picture with colours the page itself never uses: a magenta and teal checkerboard.
std::vector<std::uint8_t> sample_png(const std::filesystem::path& dir, int w = 320, int h = 200) {
  io::RgbImage img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.put(x, y, ((x / 20) + (y / 20)) % 2 == 0 ? io::Rgb{255, 0, 255} : io::Rgb{0, 160, 140});
    }
  }
  io::write_png(dir / "map.png", img);
  return read_binary(dir / "map.png");
}

// The value of attribute `attr` of the element with id `id`.
std::string attribute_of(const std::string& html, const std::string& id, const std::string& attr) {
  const std::size_t at = html.find("id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t open = html.rfind('<', at);
  const std::size_t close = html.find('>', at);
  const std::string tag = html.substr(open, close - open);
  const std::size_t a = tag.find(" " + attr + "=\"");
  if (a == std::string::npos) return "";
  const std::size_t v = a + attr.size() + 3;
  return tag.substr(v, tag.find('"', v) - v);
}

// The (x, y) points of the polyline with id `id`; none when there is no such polyline.
std::vector<std::pair<double, double>> points_of(const std::string& html, const std::string& id) {
  std::istringstream in(attribute_of(html, id, "points"));
  std::vector<std::pair<double, double>> pts;
  std::string p;
  while (in >> p) {
    const std::size_t comma = p.find(',');
    pts.emplace_back(std::stod(p.substr(0, comma)), std::stod(p.substr(comma + 1)));
  }
  return pts;
}

// The report with the distance driven at each coverage sample, d(t) = t + t^2 / 1000 m (not
// proportional to the time, so that a plot against the time would not pass for one against the
// distance).
json with_distances(json r) {
  json distance = json::array();
  for (const json& p : r["coverage_curve"]) {
    const double t = p[0];
    distance.push_back({t, t + t * t / 1000.0});
  }
  r["distance_m"] = distance.back()[1];
  r["distance_curve"] = distance;
  return r;
}

// Efficiency measures as `burrow explore` reports them: the coverage never reached 99 %.
json sample_efficiency() {
  return {{"coverage",
           {{"t50_s", 101.2},
            {"t90_s", 345.6},
            {"t99_s", nullptr},
            {"distance_t50_m", 162.0},
            {"distance_t90_m", 553.0},
            {"distance_t99_m", nullptr}}},
          {"observed_coverage",
           {{"t50_s", 95.0},
            {"t90_s", 1234.4},
            {"t99_s", 700.2},
            {"distance_t50_m", 150.0},
            {"distance_t90_m", 812.3},
            {"distance_t99_m", 1120.7}}},
          {"end_s", 754.2},
          {"end_distance_m", 1206.7},
          {"end_over_t99_observed", 1.0771}};
}

// The text of the element with id `id` up to its closing `end`.
std::string part_of(const std::string& html, const std::string& id, const std::string& end) {
  const std::size_t at = html.find("id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  return html.substr(at, html.find(end, at) - at);
}

TEST(Base64, Rfc4648Vectors) {
  auto enc = [](const std::string& s) {
    return base64_encode(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("fooba"), "Zm9vYmE=");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
  const std::vector<std::uint8_t> high = {0xff, 0xfe, 0x00, 0x80};
  EXPECT_EQ(base64_encode(high), "//4AgA==");
}

TEST(EscapeHtml, ReplacesEveryMarkupCharacter) {
  EXPECT_EQ(escape_html("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(escape_html("plain text, 1.5 m"), "plain text, 1.5 m");
  EXPECT_EQ(escape_html(std::string("x\0y", 3)), "x\xEF\xBF\xBDy");
}

TEST(ReportHtml, HasEveryPartAndTheNumbers) {
  TempDir dir;
  const std::vector<std::uint8_t> png = sample_png(dir.path());
  const std::string html = render_report_html(sample_report(), png);
  for (const char* id : {"summary", "map", "coverage", "timing", "memory", "coverage-curve"}) {
    EXPECT_EQ(count_of(html, std::string("id=\"") + id + "\""), 1u) << id;
  }
  // Header.
  for (const char* s : {"network", "wheeled", "tiled", "42", "no reachable goal"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // Key numbers, as they are formatted.
  for (const char* s : {"99.3<span class=\"unit\">%", "1,235<span class=\"unit\">m",
                        "12<span class=\"unit\">min</span> 34<span class=\"unit\">s</span>",
                        "48.3<span class=\"unit\">s</span>", "3,210", "of 3,232 m&#178;", ">7<",
                        "15.6&#215; real time"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // Memory.
  for (const char* s :
       {"1,234,567", "10.0 MiB", "8.49", "10,485,760", "123456789abcdef0", "1311768467463790320"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // The map picture is the PNG, byte for byte, enlarged by a whole factor (3) to fit.
  EXPECT_NE(html.find("src=\"data:image/png;base64," + base64_encode(png) + "\""),
            std::string::npos);
  EXPECT_NE(html.find("width=\"960\" height=\"600\""), std::string::npos);
  // Self-contained: nothing fetched, nothing run.
  for (const char* s : {"http://", "https://", "<script", "<link", "url(", "@import"}) {
    EXPECT_EQ(html.find(s), std::string::npos) << s;
  }
}

// A `burrow map` report: a mapping page, with what was read and what the points became, the
// extent in metres and the sensor's path on the map; none of a mission's parts.
TEST(ReportHtml, AMappingRunGetsAMappingPage) {
  TempDir dir;
  const std::vector<std::uint8_t> png = sample_png(dir.path());
  const nlohmann::json r = {
      {"source", "depth folder frames/ (5 frames)"},
      {"robot", "hexapod"},
      {"storage", "tiled"},
      {"resolution_m", 0.05},
      {"noise", "rgbd"},
      {"clouds_read", 4},
      {"clouds_skipped", 1},
      {"skipped", {{{"frame", 3}, {"error", "frame-3.png: <bad> header"}}}},
      {"points",
       {{"read", 2000000}, {"non_finite", 10}, {"above_clearance", 20000}, {"used", 1500000}}},
      {"known_area_m2", 22.5},
      {"bounds_cells", {-100, -40, 60, 80}},
      {"wall_time_s", 0.2},
      {"map", {{"known_cells", 9000}, {"checksum", "c6eca1c62568a084"}}},
      {"steps", {{"read", {{"mean_ms", 7.0}, {"p95_ms", 9.0}, {"max_ms", 9.5}, {"count", 5}}}}}};
  const std::string html = render_report_html(r, png);
  for (const char* id : {"summary", "map", "extent", "memory", "points", "skipped", "timing"}) {
    EXPECT_EQ(count_of(html, std::string("id=\"") + id + "\""), 1u) << id;
  }
  for (const char* id : {"coverage", "efficiency", "termination"}) {
    EXPECT_EQ(count_of(html, std::string("id=\"") + id + "\""), 0u) << id;
  }
  for (const char* s :
       {"mapping report", "depth folder frames/ (5 frames)", "hexapod", "5.00 cm", "rgbd",
        "1 skipped", "2,000,000", "75.0 % used", "50.0 ms a frame", "-5.00 m", "3.00 m", "-2.00 m",
        "4.00 m", "8.00 &#215; 6.00 m", "20,000", "1,500,000", "sensor's positions",
        "frame-3.png: &lt;bad&gt; header", "c6eca1c62568a084"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  EXPECT_EQ(html.find("unnamed world"), std::string::npos);
  EXPECT_EQ(html.find("<bad>"), std::string::npos);  // escaped
}

// The header says how the map's pose came about: the true pose, the seed's drift or another.
TEST(ReportHtml, TheHeaderNamesTheLocalization) {
  auto chip_of = [](const json& r) {
    const std::string html = render_report_html(r, {});
    const std::string start = "localization<b>";
    const auto at = html.find(start);
    if (at == std::string::npos) return std::string("(no chip)");
    return html.substr(at + start.size(), html.find("</b>", at) - at - start.size());
  };
  json r = sample_report();  // seed 42
  r.erase("drift");
  r.erase("perfect_localization");
  EXPECT_EQ(chip_of(r), "&#8212;");  // a report from before either field
  r["perfect_localization"] = false;
  r["drift"] = {{"seed", 42}, {"scale", 1.0}};
  EXPECT_EQ(chip_of(r), "drifting");
  r["drift"]["seed"] = 7;
  EXPECT_EQ(chip_of(r), "drift seed 7");
  r["drift"]["scale"] = 2.0;
  EXPECT_EQ(chip_of(r), "drift seed 7, scale 2.00");
  r["drift"]["seed"] = 42;
  EXPECT_EQ(chip_of(r), "drift seed 42, scale 2.00");
  r["perfect_localization"] = true;
  EXPECT_EQ(chip_of(r), "perfect");
}

TEST(ReportHtml, TheObservedCurveIsDrawnOnTheCoverageCurvesAxes) {
  json r = sample_report(21);
  EXPECT_EQ(render_report_html(r, {}).find("id=\"observed-curve\""), std::string::npos);
  // The observed curve: the coverage's samples, 0.005 higher from the 5th on.
  json observed = r["coverage_curve"];
  for (std::size_t k = 4; k < observed.size(); ++k) {
    observed[k][1] = observed[k][1].get<double>() + 0.005;
  }
  r["observed_coverage_curve"] = observed;
  const std::string html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "id=\"observed-curve\""), 1u);
  EXPECT_NE(html.find("dashed: measured by the sensor"), std::string::npos);
  const auto map_pts = points_of(html, "coverage-curve");
  const auto seen_pts = points_of(html, "observed-curve");
  ASSERT_EQ(map_pts.size(), 21u);
  ASSERT_EQ(seen_pts.size(), 21u);
  // Same x for the same sample; the same y up to the 4th, higher (smaller y) after.
  const double px_per_unit =
      (map_pts[20].second - map_pts[0].second) /
      (r["coverage_curve"][20][1].get<double>() - r["coverage_curve"][0][1].get<double>());
  for (std::size_t k = 0; k < 21; ++k) {
    EXPECT_NEAR(seen_pts[k].first, map_pts[k].first, 1e-9) << k;
    EXPECT_NEAR(seen_pts[k].second - map_pts[k].second, k < 4 ? 0.0 : 0.005 * px_per_unit, 0.11)
        << k;
  }
}

TEST(ReportHtml, CoverageCurveHasOnePointPerSampleOnAffineAxes) {
  const json r = sample_report(37);
  const std::string html = render_report_html(r, {});
  std::istringstream in(attribute_of(html, "coverage-curve", "points"));
  std::vector<std::pair<double, double>> pts;
  std::string p;
  while (in >> p) {
    const std::size_t comma = p.find(',');
    ASSERT_NE(comma, std::string::npos) << p;
    pts.emplace_back(std::stod(p.substr(0, comma)), std::stod(p.substr(comma + 1)));
  }
  ASSERT_EQ(pts.size(), 37u);
  // Screen coordinates are an affine map of (t, coverage): fit it on the first and last
  // samples, every other sample must lie on it (to the 0.1 px the page rounds to).
  const auto& curve = r["coverage_curve"];
  const double t0 = curve[0][0], t1 = curve[36][0], c0 = curve[0][1], c1 = curve[36][1];
  const double ax = (pts[36].first - pts[0].first) / (t1 - t0);
  const double ay = (pts[36].second - pts[0].second) / (c1 - c0);
  EXPECT_GT(ax, 0.0);  // time to the right
  EXPECT_LT(ay, 0.0);  // coverage up
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double t = curve[k][0], c = curve[k][1];
    EXPECT_NEAR(pts[k].first, pts[0].first + ax * (t - t0), 0.11) << k;
    EXPECT_NEAR(pts[k].second, pts[0].second + ay * (c - c0), 0.11) << k;
  }
  // Axes: 754 s is drawn in minutes, with labels, and 100 % at the top.
  EXPECT_NE(html.find("sim time (min)"), std::string::npos);
  EXPECT_NE(html.find(">100 %</text>"), std::string::npos);
  EXPECT_NE(html.find(">99.3 %</text>"), std::string::npos);  // the final value, labelled
}

TEST(ReportHtml, CoverageAgainstDistanceSharesTheTimePlotsYAxis) {
  const json r = with_distances(sample_report(37));
  const std::string html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "id=\"coverage-distance\""), 1u);
  EXPECT_EQ(count_of(html, "id=\"coverage-distance-curve\""), 1u);
  EXPECT_NE(html.find("Coverage against distance driven"), std::string::npos);
  EXPECT_NE(html.find("distance driven (m)"), std::string::npos);  // 1,323 m: metres
  const auto by_time = points_of(html, "coverage-curve");
  const auto by_distance = points_of(html, "coverage-distance-curve");
  ASSERT_EQ(by_time.size(), 37u);
  ASSERT_EQ(by_distance.size(), 37u);
  // Both plots run from 0 at the left edge to the mission's end (754.2 s, d(754.2 s) m) at the
  // right one: x = left + d / d_end * (right - left); the same coverage at the same height.
  const double left = by_time.front().first, right = by_time.back().first;
  const double d_end = r["distance_m"];
  for (std::size_t k = 0; k < 37; ++k) {
    const double d = r["distance_curve"][k][1];
    EXPECT_NEAR(by_distance[k].first, left + d / d_end * (right - left), 0.11) << k;
    EXPECT_NEAR(by_distance[k].second, by_time[k].second, 1e-9) << k;
  }
  // Not the time plot's x: d is not proportional to t.
  EXPECT_GT(std::fabs(by_distance[18].first - by_time[18].first), 20.0);
  EXPECT_EQ(html.find("id=\"observed-distance-curve\""), std::string::npos);  // none observed
}

TEST(ReportHtml, TheDistanceAxisIsInKilometresFrom2000Metres) {
  json r = with_distances(sample_report(11));
  EXPECT_EQ(render_report_html(r, {}).find("distance driven (km)"), std::string::npos);
  for (json& p : r["distance_curve"]) p[1] = p[1].get<double>() * 2.0;  // 2,646 m
  r["distance_m"] = r["distance_m"].get<double>() * 2.0;
  const std::string html = render_report_html(r, {});
  EXPECT_NE(html.find("distance driven (km)"), std::string::npos);
  EXPECT_NE(html.find(">2.5</text>"), std::string::npos);  // ticks every 0.5 km
  EXPECT_EQ(html.find(">2500</text>"), std::string::npos);
}

TEST(ReportHtml, TheObservedCurveAgainstDistanceIsPairedByTime) {
  json r = with_distances(sample_report(21));
  r["observed_coverage_curve"] = r["coverage_curve"];
  // The distances out of order, the 3rd sample's missing and malformed entries among them:
  // every coverage sample but the 3rd has its distance.
  json distance = r["distance_curve"];
  distance.erase(2);
  std::reverse(distance.begin(), distance.end());
  distance.push_back("bad");
  distance.push_back(json::array({5.0}));
  distance.push_back(json::array({r["coverage_curve"][2][0], "far"}));
  r["distance_curve"] = distance;
  const std::string html = render_report_html(r, {});
  const auto map_pts = points_of(html, "coverage-distance-curve");
  const auto seen_pts = points_of(html, "observed-distance-curve");
  ASSERT_EQ(map_pts.size(), 20u);
  ASSERT_EQ(seen_pts.size(), 20u);
  const auto by_time = points_of(html, "coverage-curve");
  ASSERT_EQ(by_time.size(), 21u);
  for (std::size_t k = 0; k < 20; ++k) {
    const std::size_t sample = k < 2 ? k : k + 1;
    EXPECT_EQ(seen_pts[k], map_pts[k]) << k;  // the same samples: the same points
    EXPECT_NEAR(map_pts[k].second, by_time[sample].second, 1e-9) << k;
  }
  EXPECT_LT(map_pts[1].first, map_pts[2].first);  // the 2nd sample, then the 4th
  EXPECT_NE(part_of(html, "coverage-distance", "</section>").find("20 samples"), std::string::npos);
}

TEST(ReportHtml, NoDistancesNoDistancePlot) {
  json r = sample_report();
  std::string html = render_report_html(r, {});  // an older build's report
  EXPECT_EQ(html.find("id=\"coverage-distance"), std::string::npos);
  EXPECT_EQ(html.find("against distance"), std::string::npos);
  EXPECT_EQ(count_of(html, "<div class=\"row\">"), 1u);  // no empty row either
  r["distance_curve"] = "bad";
  EXPECT_EQ(render_report_html(r, {}).find("id=\"coverage-distance"), std::string::npos);
  // A distance curve without a usable sample, or none at the coverage's times: the card says so.
  for (const json& d :
       {json::array(), json::array({"bad", json::array({1.0}), json::array({0.5, 3.0})})}) {
    r["distance_curve"] = d;
    html = render_report_html(r, {});
    EXPECT_EQ(count_of(html, "id=\"coverage-distance\""), 1u) << d;
    EXPECT_NE(html.find("no distance samples"), std::string::npos) << d;
    EXPECT_EQ(html.find("id=\"coverage-distance-curve\""), std::string::npos) << d;
  }
}

TEST(ReportHtml, EfficiencyTableShowsTimesAndDistancesAndDashesForNulls) {
  // A threshold's cell: the time, the distance under it.
  auto cell = [](const std::string& t, const std::string& d) {
    return "<td>" + t + "<div class=\"note\">" + d + "</div></td>";
  };
  const std::string dash = "<td>&#8212;</td>";  // never reached
  json r = sample_report();
  r["efficiency"] = sample_efficiency();
  std::string html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "id=\"efficiency\""), 1u);
  EXPECT_NE(html.find("<th>T50</th><th>T90</th><th>T99</th>"), std::string::npos);
  EXPECT_NE(part_of(html, "efficiency-coverage", "</tr>")
                .find("<td>coverage</td>" + cell("101 s", "162 m") + cell("346 s", "553 m") + dash),
            std::string::npos);
  EXPECT_NE(part_of(html, "efficiency-observed_coverage", "</tr>")
                .find("<td>observed coverage</td>" + cell("95.0 s", "150 m") +
                      cell("1,234 s", "812 m") + cell("700 s", "1,121 m")),
            std::string::npos);
  EXPECT_NE(part_of(html, "efficiency-end", "</div>")
                .find("Mission end: 754 s / 1,207 m &#183; end / T99 (observed): 1.08"),
            std::string::npos);
  // Nulls and mistyped values are dashes; a time without its distance keeps the time.
  r["efficiency"]["end_over_t99_observed"] = nullptr;
  r["efficiency"]["end_distance_m"] = "far";
  r["efficiency"]["coverage"] = "bad";
  r["efficiency"]["observed_coverage"].erase("distance_t50_m");
  html = render_report_html(r, {});
  EXPECT_NE(part_of(html, "efficiency-end", "</div>")
                .find("Mission end: 754 s / &#8212; &#183; end / T99 (observed): &#8212;"),
            std::string::npos);
  EXPECT_NE(
      part_of(html, "efficiency-coverage", "</tr>").find("<td>coverage</td>" + dash + dash + dash),
      std::string::npos);
  EXPECT_NE(part_of(html, "efficiency-observed_coverage", "</tr>")
                .find("<td>observed coverage</td>" + cell("95.0 s", "&#8212;")),
            std::string::npos);
  r["efficiency"] = json::object();
  EXPECT_EQ(count_of(part_of(render_report_html(r, {}), "efficiency", "</section>"), "&#8212;"),
            8u);  // 6 cells, the end and the ratio
}

TEST(ReportHtml, AReportWithoutEfficiencyStillRenders) {
  json r = with_distances(sample_report());
  std::string html = render_report_html(r, {});
  EXPECT_EQ(html.find("id=\"efficiency"), std::string::npos);
  EXPECT_EQ(count_of(html, "id=\"coverage-distance-curve\""), 1u);
  for (const json& odd : {json(5), json("fast"), json::array({1, 2})}) {
    r["efficiency"] = odd;
    html = render_report_html(r, {});
    EXPECT_EQ(html.find("id=\"efficiency"), std::string::npos) << odd;
    EXPECT_NE(html.find("id=\"timing\""), std::string::npos) << odd;
  }
  // Both, on a page of their own row.
  r["efficiency"] = sample_efficiency();
  html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "<div class=\"row\">"), 2u);
  EXPECT_LT(html.find("id=\"coverage-distance\""), html.find("id=\"efficiency\""));
}

TEST(ReportHtml, TimingTableAndBarsFollowTheSteps) {
  const std::string html = render_report_html(sample_report(), {});
  const std::size_t timing = html.find("id=\"timing\"");
  ASSERT_NE(timing, std::string::npos);
  const std::string part = html.substr(timing);
  EXPECT_EQ(count_of(part, "<tr><td>"), 4u);        // one row a process
  EXPECT_EQ(count_of(part, "class=\"mean\""), 4u);  // one bar a process
  // Sorted by total time: traversability 17.0 s, insert 4.7 s, planning 2.9 s, frontiers.
  const std::size_t a = part.find("<tr><td>traversability"), b = part.find("<tr><td>insert"),
                    c = part.find("<tr><td>planning"), d = part.find("<tr><td>frontiers");
  ASSERT_NE(d, std::string::npos);
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  EXPECT_LT(c, d);
  for (const char* s :
       {"1.25 ms", "2.50 ms", "9.75 ms", "3,771", "0.042 ms", "55.0 ms", "140 ms", "17.0 s"}) {
    EXPECT_NE(part.find(s), std::string::npos) << s;
  }
  // The bar scale ends at the largest p95 (55 ms -> 60 ms); planning's max (140 ms) is beyond
  // it and so is written out.
  EXPECT_NE(part.find(">60 ms</text>"), std::string::npos);
  EXPECT_EQ(part.find(">70 ms</text>"), std::string::npos);
  EXPECT_NE(part.find("max 140 ms"), std::string::npos);
}

TEST(ReportHtml, EscapesEveryStringFromTheReport) {
  json r = sample_report();
  r["world"] = "<script>alert('w')</script>";
  r["robot"] = "\"><img src=x onerror=alert(1)>";
  r["storage"] = "</style><b>s</b>";
  r["termination"] = "<i>odd</i> & more";
  r["seed"] = "<u>7</u>";
  r["map"]["checksum"] = "<em>ck</em>";
  r["steps"]["<svg onload=alert(2)>"] = {
      {"mean_ms", 1.0}, {"p95_ms", 2.0}, {"max_ms", 3.0}, {"count", 4}};
  const std::string html = render_report_html(r, {});
  for (const char* raw :
       {"<script", "<img", "<b>s", "<i>odd", "<u>", "<em>", "<svg onload", "onerror=alert(1)>"}) {
    EXPECT_EQ(html.find(raw), std::string::npos) << raw;
  }
  EXPECT_EQ(count_of(html, "</style>"), 1u);  // the page's own
  for (const char* escaped : {"&lt;script&gt;alert(&#39;w&#39;)&lt;/script&gt;",
                              "&quot;&gt;&lt;img src=x", "&lt;/style&gt;", "&lt;i&gt;odd",
                              "&amp; more", "&lt;u&gt;7", "&lt;em&gt;ck", "&lt;svg onload"}) {
    EXPECT_NE(html.find(escaped), std::string::npos) << escaped;
  }
}

TEST(ReportHtml, MissedRegionsAreListedWhenTheReportHasThem) {
  json r = sample_report();
  EXPECT_EQ(render_report_html(r, {}).find("id=\"missed\""), std::string::npos);  // no truth
  r["missed_area_m2"] = 22.5;
  r["missed_regions"] = json::array();
  EXPECT_NE(render_report_html(r, {}).find("every reachable cell was seen"), std::string::npos);
  r["missed_regions"] = {{{"x", 64.26},
                          {"y", -3.5},
                          {"area_m2", 20.0},
                          {"observed_area_m2", 19.5},
                          {"bounds_m", {60.0, -5.0, 68.0, -2.5}}},
                         {{"x", 1.0}, {"y", 2.0}, {"area_m2", 2.5}, {"bounds_m", "bad"}},
                         "bad"};
  EXPECT_EQ(render_report_html(r, {}).find("id=\"missed-split\""), std::string::npos);
  r["missed_observed_area_m2"] = 20.0;
  const std::string html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "id=\"missed\""), 1u);
  for (const char* s : {"22.5 m&#178; in all",
                        "Of that, 20.0 m&#178; the sensor measured (explored, but the drifting "
                        "pose drew it elsewhere) and 2.50 m&#178; it never measured.",
                        "<td>64.3</td><td>-3.5</td><td>20.0 m&#178;</td><td>19.5 m&#178;</td>"
                        "<td>8.0 &#215; 2.5 m</td>",
                        "<td>1.0</td><td>2.0</td><td>2.5 m&#178;</td><td>&#8212;</td><td>&#8212;"
                        "</td>"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  EXPECT_EQ(count_of(html, "<tr><td>"), 2u + count_of(render_report_html(sample_report(), {}),
                                                      "<tr><td>"));  // "bad" gives no row
}

TEST(ReportHtml, ObservedCoverageAndTheLocalizationErrorGoWithTheMissedRegions) {
  json r = sample_report();
  r["missed_area_m2"] = 22.5;
  r["missed_regions"] = json::array();
  EXPECT_EQ(render_report_html(r, {}).find("id=\"observed\""), std::string::npos);
  r["observed_coverage"] = 0.99876;
  std::string html = render_report_html(r, {});
  EXPECT_NE(html.find("placed with the true pose: 99.9 % of the reachable area.</div>"),
            std::string::npos);
  r["localization"] = {{"position_error_m", 1.354}, {"max_position_error_m", 1.825}};
  html = render_report_html(r, {});
  EXPECT_EQ(count_of(html, "id=\"observed\""), 1u);
  EXPECT_NE(html.find("99.9 % of the reachable area. The localization's estimate ended 1.35 m "
                      "off (at most 1.82 m).</div>"),
            std::string::npos);
  r["localization"] = "bad";
  EXPECT_NE(render_report_html(r, {}).find("99.9 % of the reachable area.</div>"),
            std::string::npos);
}

TEST(ReportHtml, AnIncompleteReportStillGivesAPage) {
  const std::string html = render_report_html(json::object(), {});
  for (const char* id : {"summary", "map", "coverage", "timing", "memory"}) {
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_NE(html.find("no map picture"), std::string::npos);
  EXPECT_NE(html.find("no coverage samples"), std::string::npos);
  EXPECT_NE(html.find("no timing data"), std::string::npos);
  // Mistyped fields are dashes, not exceptions.
  json odd;
  odd["coverage"] = "high";
  odd["steps"] = {{"insert", "fast"}};
  odd["coverage_curve"] =
      json::array({json::array({0, 0.1}), "bad", json::array({1}), json::array({2.0, 0.5})});
  odd["map"] = 5;
  const std::string page = render_report_html(odd, {});
  EXPECT_NE(page.find("Coverage</div><div class=\"value\">&#8212;"), std::string::npos);
  std::istringstream pts(attribute_of(page, "coverage-curve", "points"));
  EXPECT_EQ(
      std::distance(std::istream_iterator<std::string>(pts), std::istream_iterator<std::string>()),
      2);  // the two well-formed samples
}

TEST(ReportHtml, WriteIsAtomicAndWritesThePage) {
  TempDir dir;
  const auto p = dir.path() / "report.html";
  write_report_html(p, sample_report(), {});
  EXPECT_EQ(read_text(p), render_report_html(sample_report(), {}));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);  // no temporary left behind
  EXPECT_THROW(write_report_html(dir.path() / "missing" / "r.html", sample_report(), {}),
               std::runtime_error);
}

// --- rendered by a real browser ------------------------------------------------------------

constexpr const char* kChromium = "/usr/bin/chromium";

// Runs headless Chromium on `page` with `mode` (--dump-dom, --screenshot=...), stdout to
// `out`; returns the exit status. A fresh profile each run, nothing fetched from the network,
// and a hard limit so a hung browser fails the test instead of stalling it.
int run_chromium(const std::filesystem::path& work, const std::string& mode,
                 const std::filesystem::path& page, const std::filesystem::path& out) {
  // A profile directory per run, named after the output.
  const auto profile = work / (out.stem().string() + "-profile");
  const std::string cmd = std::string("timeout 60 ") + kChromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update"
                          " --disable-sync --hide-scrollbars --user-data-dir='" +
                          profile.string() + "' " + mode + " 'file://" + page.string() + "' > '" +
                          out.string() + "' 2> '" + (work / "chromium.log").string() + "'";
  return std::system(cmd.c_str());
}

TEST(ReportHtmlInChromium, RendersEveryPartAndTheMapPicture) {
  if (!std::filesystem::exists(kChromium)) {
    GTEST_SKIP() << "headless Chromium not installed at " << kChromium
                 << " (Debian package `chromium`, see scripts/bootstrap)";
  }
  TempDir dir;
  const auto page = dir.path() / "report.html";
  json r = with_distances(sample_report());
  r["efficiency"] = sample_efficiency();
  write_report_html(page, r, sample_png(dir.path()));

  ASSERT_EQ(run_chromium(dir.path(), "--dump-dom", page, dir.path() / "dom.html"), 0)
      << read_text(dir.path() / "chromium.log");
  const std::string dom = read_text(dir.path() / "dom.html");
  for (const char* id : {"summary", "map", "coverage", "timing", "memory", "coverage-curve",
                         "coverage-distance-curve", "efficiency"}) {
    EXPECT_NE(dom.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_NE(dom.find("traversability"), std::string::npos);
  EXPECT_NE(dom.find("<polyline"), std::string::npos);

  const auto shot = dir.path() / "shot.png";
  ASSERT_EQ(run_chromium(dir.path(), "--screenshot='" + shot.string() + "' --window-size=1200,1600",
                         page, dir.path() / "shot.log"),
            0)
      << read_text(dir.path() / "chromium.log");
  ASSERT_TRUE(std::filesystem::exists(shot));
  const io::RgbImage img = io::read_png_rgb(shot);
  EXPECT_EQ(img.width(), 1200);
  EXPECT_EQ(img.height(), 1600);
  std::set<std::uint32_t> colours;
  std::size_t magenta = 0, teal = 0;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const io::Rgb c = img.at(x, y);
      colours.insert((std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b);
      magenta += c.r > 235 && c.g < 20 && c.b > 235;
      teal += c.r < 20 && c.g > 145 && c.g < 175 && c.b > 125 && c.b < 155;
    }
  }
  // Not blank: text, plots and shading give many colours.
  EXPECT_GT(colours.size(), 200u);
  // The embedded picture was decoded and drawn: 960 x 600 px on screen, half of it each colour.
  EXPECT_GT(magenta, 200000u);
  EXPECT_GT(teal, 200000u);
}

}  // namespace
}  // namespace burrow::report
