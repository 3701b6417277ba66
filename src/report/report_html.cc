#include "burrow/report/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "burrow/io/atomic_file.h"

namespace burrow::report {

using nlohmann::json;

std::string escape_html(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // C0 controls other than tab and newlines are not allowed in HTML text.
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') {
          out += "\xEF\xBF\xBD";  // U+FFFD
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 3 <= bytes.size(); k += 3) {
    const std::uint32_t v =
        (std::uint32_t{bytes[k]} << 16) | (std::uint32_t{bytes[k + 1]} << 8) | bytes[k + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (const std::size_t rest = bytes.size() - k; rest > 0) {
    std::uint32_t v = std::uint32_t{bytes[k]} << 16;
    if (rest == 2) v |= std::uint32_t{bytes[k + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

constexpr const char* kDash = "&#8212;";  // what a missing value shows as

// --- reading the report leniently ----------------------------------------------------------

const json* field(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::optional<double> number_at(const json& j, const char* key) {
  const json* v = field(j, key);
  if (v == nullptr || !v->is_number()) return std::nullopt;
  const double d = v->get<double>();
  if (!std::isfinite(d)) return std::nullopt;
  return d;
}

// A string field as it is; any other value as its JSON text; nothing when missing or null.
std::optional<std::string> text_at(const json& j, const char* key) {
  const json* v = field(j, key);
  if (v == nullptr || v->is_null()) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  return v->dump();
}

// --- number formatting ---------------------------------------------------------------------

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);  // no "-0.0"
  return s;
}

// Digits grouped by thousands with commas: 1234567 -> "1,234,567".
std::string grouped(std::uint64_t v) {
  std::string digits = std::to_string(v);
  std::string out;
  const std::size_t n = digits.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && (n - k) % 3 == 0) out += ',';
    out += digits[k];
  }
  return out;
}

// A quantity with about three significant digits, grouped when large: 0.0123, 1.23, 12.3, 123,
// 1,234.
std::string quantity(double v) {
  const double a = std::fabs(v);
  if (a == 0.0) return "0";
  if (a >= 1000.0) {
    const std::string s = grouped(static_cast<std::uint64_t>(std::llround(a)));
    return v < 0 ? "-" + s : s;
  }
  const int digits = a >= 100.0 ? 0 : a >= 10.0 ? 1 : a >= 1.0 ? 2 : a >= 0.1 ? 3 : 4;
  return fixed(v, digits);
}

std::string milliseconds(double ms) {
  const double a = std::fabs(ms);
  return fixed(ms, a >= 100.0 ? 0 : a >= 10.0 ? 1 : a >= 1.0 ? 2 : 3);
}

// "45.2 s", "12 min 03 s", "2 h 05 min".
std::string duration(double s) {
  if (s < 60.0) return fixed(s, s < 10.0 ? 2 : 1) + " s";
  const auto total = static_cast<long long>(std::llround(s));
  char buf[64];
  if (total < 3600) {
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", total / 3600, (total % 3600) / 60);
  }
  return buf;
}

// The same, with the units small, for the key-number cards: "12<unit>min</unit> 34<unit>s</unit>".
std::string duration_html(double s) {
  auto unit = [](const char* u) { return std::string("<span class=\"unit\">") + u + "</span>"; };
  if (s < 60.0) return fixed(s, s < 10.0 ? 2 : 1) + unit("s");
  const auto total = static_cast<long long>(std::llround(s));
  char rest[8];
  if (total < 3600) {
    std::snprintf(rest, sizeof rest, "%02lld", total % 60);
    return std::to_string(total / 60) + unit("min") + " " + rest + unit("s");
  }
  std::snprintf(rest, sizeof rest, "%02lld", (total % 3600) / 60);
  return std::to_string(total / 3600) + unit("h") + " " + rest + unit("min");
}

// Axis labels: as many decimals as the tick step needs (step 2 -> "4", step 0.5 -> "1.5").
std::string tick_label(double v, double step) {
  const int digits = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  return fixed(v, digits);
}

std::string bytes_text(double b) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024.0 && u < 4) {
    b /= 1024.0;
    ++u;
  }
  return (u == 0 ? fixed(b, 0) : quantity(b)) + " " + kUnits[u];
}

// A round step for about `target` ticks over `range` (1, 2 or 5 times a power of ten).
double nice_step(double range, int target) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
}

// Coordinates in SVG text: one decimal, enough at the sizes drawn.
std::string coord(double v) {
  return fixed(v, 1);
}

// --- the PNG's size, from its IHDR chunk ----------------------------------------------------

struct PngSize {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

std::optional<PngSize> png_size(const std::vector<std::uint8_t>& png) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (png.size() < 24 || !std::equal(kSignature, kSignature + 8, png.begin()) ||
      !std::equal(png.begin() + 12, png.begin() + 16, "IHDR")) {
    return std::nullopt;
  }
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t{png[at]} << 24) | (std::uint32_t{png[at + 1]} << 16) |
           (std::uint32_t{png[at + 2]} << 8) | png[at + 3];
  };
  PngSize s{be32(16), be32(20)};
  if (s.width == 0 || s.height == 0) return std::nullopt;
  return s;
}

// --- page parts ----------------------------------------------------------------------------

constexpr const char* kStyle = R"css(
:root{--bg:#eef1f5;--card:#fff;--ink:#1b2230;--muted:#687385;--line:#e3e7ed;--accent:#2563eb;
--accent-soft:#bfd3fb;--good:#15803d;--warn:#b45309;--bad:#b91c1c}
*{box-sizing:border-box}
html{background:var(--bg)}
body{margin:0;color:var(--ink);font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,
"DejaVu Sans",sans-serif}
.wrap{max-width:1160px;margin:0 auto;padding:0 24px}
header.top{background:linear-gradient(135deg,#0f172a 0%,#1e3a5f 60%,#24507a 100%);color:#fff;
padding:26px 0 52px}
.eyebrow{font-size:12px;letter-spacing:.14em;text-transform:uppercase;color:#93b4d8}
h1{font-size:28px;line-height:1.2;margin:4px 0 0;font-weight:650}
.chips{display:flex;flex-wrap:wrap;gap:8px;margin-top:16px;align-items:center}
.chip{background:rgba(255,255,255,.09);border:1px solid rgba(255,255,255,.18);border-radius:999px;
padding:3px 12px;font-size:13px;color:#dbe6f3}
.chip b{color:#fff;font-weight:600;margin-left:4px}
.badge{border-radius:999px;padding:3px 12px;font-size:13px;font-weight:600;color:#fff}
.badge.good{background:var(--good)}.badge.warn{background:var(--warn)}
.badge.bad{background:var(--bad)}.badge.other{background:#4b5563}
.kpis{display:grid;grid-template-columns:repeat(6,1fr);gap:14px;margin-top:-34px}
.kpi,.card{background:var(--card);border-radius:12px;
box-shadow:0 1px 2px rgba(16,24,40,.06),0 2px 6px rgba(16,24,40,.08)}
.kpi{padding:14px 16px 13px;min-width:0}
.label{font-size:11.5px;text-transform:uppercase;letter-spacing:.07em;color:var(--muted);
font-weight:600}
.value{font-size:25px;font-weight:650;margin-top:3px;font-variant-numeric:tabular-nums;
white-space:nowrap;overflow:hidden;text-overflow:ellipsis}
.unit{font-size:14px;color:var(--muted);margin-left:3px;font-weight:500}
.note{font-size:12.5px;color:var(--muted);margin-top:2px}
.meter{height:6px;background:#e5e9f0;border-radius:3px;overflow:hidden;margin-top:8px}
.meter>i{display:block;height:100%;background:var(--accent);border-radius:3px}
.card{padding:18px 22px 20px;margin-top:18px}
h2{font-size:17px;margin:0 0 2px;font-weight:650}
.card>.note{margin:0 0 12px}
.row{display:grid;grid-template-columns:minmax(0,3fr) minmax(0,2fr);gap:18px}
.row>.card{margin-top:18px}
figure{margin:6px 0 0;text-align:center}
figure img{max-width:100%;max-height:82vh;height:auto;object-fit:contain;border-radius:8px;
background:#808080;box-shadow:0 0 0 1px var(--line)}
figure img.pixelated{image-rendering:pixelated}
figcaption{font-size:12.5px;color:var(--muted);margin-top:8px}
.empty{color:var(--muted);padding:40px 0;text-align:center;border:1px dashed var(--line);
border-radius:8px}
svg{display:block;width:100%;height:auto}
svg text{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif}
.memgrid{display:grid;grid-template-columns:1fr 1fr;gap:12px;margin-top:10px}
.memgrid>div{background:#f6f8fb;border-radius:10px;padding:12px 14px;min-width:0}
.memgrid .value{font-size:21px}
.mono{font-family:"DejaVu Sans Mono",ui-monospace,Menlo,monospace;font-size:13px;
word-break:break-all}
table{border-collapse:collapse;width:100%;font-variant-numeric:tabular-nums;margin-top:14px}
th,td{padding:7px 10px;border-bottom:1px solid var(--line);text-align:right;white-space:nowrap}
th:first-child,td:first-child{text-align:left}
th{font-size:11.5px;text-transform:uppercase;letter-spacing:.06em;color:var(--muted);
font-weight:600}
tbody tr:last-child td{border-bottom:none}
td.share{width:22%}
td.share .meter{margin:0;display:inline-block;width:calc(100% - 60px);vertical-align:middle}
td.share span{display:inline-block;width:56px;text-align:right;color:var(--muted)}
.legend{display:flex;gap:18px;font-size:12.5px;color:var(--muted);margin-top:4px}
.legend i{display:inline-block;width:12px;height:12px;border-radius:3px;margin-right:6px;
vertical-align:-1px}
table.efficiency td{vertical-align:top}
table.efficiency td:first-child{white-space:normal}
table.efficiency td .note{margin:0}
footer{color:var(--muted);font-size:12px;text-align:center;padding:22px 0 30px}
)css";

struct Termination {
  std::string label;
  const char* css;
};

Termination termination_of(const std::optional<std::string>& t) {
  if (!t) return {kDash, "other"};
  if (*t == "no_reachable_goal") return {"complete &#183; no reachable goal left", "good"};
  if (*t == "time_limit") return {"stopped &#183; time limit", "warn"};
  if (*t == "stuck") return {"stopped &#183; robot stuck", "bad"};
  return {escape_html(*t), "other"};
}

std::string chip(const char* name, const std::optional<std::string>& value) {
  return std::string("<span class=\"chip\">") + name + "<b>" +
         (value ? escape_html(*value) : std::string(kDash)) + "</b></span>";
}

// One key-number card. `value` and `note` are HTML already.
std::string kpi(const char* label, const std::string& value, const char* unit,
                const std::string& note, std::optional<double> meter = std::nullopt) {
  std::string s = "<div class=\"kpi\"><div class=\"label\">";
  s += label;
  s += "</div><div class=\"value\">" + value;
  if (unit != nullptr && value != kDash)
    s += std::string("<span class=\"unit\">") + unit + "</span>";
  s += "</div>";
  if (meter) {
    s += "<div class=\"meter\"><i style=\"width:" + fixed(std::clamp(*meter, 0.0, 1.0) * 100.0, 1) +
         "%\"></i></div>";
  }
  if (!note.empty()) s += "<div class=\"note\">" + note + "</div>";
  s += "</div>";
  return s;
}

std::string or_dash(const std::optional<double>& v, std::string (*format)(double)) {
  return v ? format(*v) : std::string(kDash);
}

// How the pose the map was drawn with came about: the true pose, the robot's drift from the
// mission's seed, or another drift (explore --drift-seed, --drift-scale). Nothing for a report
// that says neither.
std::optional<std::string> localization_text(const json& r) {
  const json* perfect = field(r, "perfect_localization");
  if (perfect != nullptr && perfect->is_boolean() && perfect->get<bool>()) return "perfect";
  const json* drift = field(r, "drift");
  if (drift == nullptr || !drift->is_object()) return std::nullopt;
  const auto seed = text_at(*drift, "seed");
  const auto scale = number_at(*drift, "scale");
  if (!seed || !scale) return std::nullopt;
  if (seed == text_at(r, "seed") && *scale == 1.0) return "drifting";
  std::string s = "drift seed " + *seed;
  if (*scale != 1.0) s += ", scale " + quantity(*scale);
  return s;
}

std::string header_part(const json& r) {
  const auto world = text_at(r, "world");
  const auto robot = text_at(r, "robot");
  const Termination term = termination_of(text_at(r, "termination"));
  std::string s = "<header class=\"top\" id=\"summary\"><div class=\"wrap\">";
  s += "<div class=\"eyebrow\">burrow &#183; exploration mission report</div>";
  s += "<h1>" + (world ? escape_html(*world) : std::string("unnamed world"));
  if (robot)
    s += " <span style=\"font-weight:400;color:#a9c1dc\">with the " + escape_html(*robot) +
         " robot</span>";
  s += "</h1><div class=\"chips\">";
  s += chip("world", world);
  s += chip("robot", robot);
  s += chip("storage", text_at(r, "storage"));
  s += chip("seed", text_at(r, "seed"));
  s += chip("localization", localization_text(r));
  s += std::string("<span class=\"badge ") + term.css + "\" id=\"termination\">" + term.label +
       "</span>";
  s += "</div></div></header>";
  return s;
}

std::string key_numbers(const json& r) {
  const auto coverage = number_at(r, "coverage");
  const auto distance = number_at(r, "distance_m");
  const auto sim = number_at(r, "sim_time_s");
  const auto wall = number_at(r, "wall_time_s");
  const auto explored = number_at(r, "explored_area_m2");
  const auto reachable = number_at(r, "reachable_area_m2");
  const auto hits = number_at(r, "local_budget_hits");

  std::string s = "<div class=\"wrap\"><div class=\"kpis\">";
  s += kpi("Coverage", coverage ? fixed(*coverage * 100.0, 1) : kDash, "%", "of the reachable area",
           coverage);
  s += kpi("Distance", or_dash(distance, quantity), "m",
           distance && sim && *sim > 0.0 ? "mean " + fixed(*distance / *sim, 2) + " m/s" : "");
  s += kpi("Sim time", or_dash(sim, duration_html), nullptr, "simulated");
  s += kpi("Wall time", or_dash(wall, duration_html), nullptr,
           sim && wall && *wall > 0.0 ? quantity(*sim / *wall) + "&#215; real time" : "");
  s += kpi("Explored", or_dash(explored, quantity), "m&#178;",
           reachable ? "of " + quantity(*reachable) + " m&#178; reachable" : "");
  s += kpi("Budget hits", hits ? grouped(static_cast<std::uint64_t>(std::max(0.0, *hits))) : kDash,
           nullptr, "local horizon reached");
  s += "</div>";
  return s;
}

std::string map_part(const std::vector<std::uint8_t>& png,
                     const char* note =
                         "Hillshaded elevation with the trajectory, frontiers and "
                         "goals") {
  std::string s = "<section class=\"card\" id=\"map\"><h2>Map</h2><div class=\"note\">";
  s += note;
  s += "</div>";
  if (png.empty()) {
    s += "<div class=\"empty\">no map picture</div></section>";
    return s;
  }
  const auto size = png_size(png);
  s += "<figure><img alt=\"map of the explored area\" src=\"data:image/png;base64,";
  s += base64_encode(png);
  s += '"';
  if (size) {
    // Small pictures are enlarged by a whole factor with crisp cells; large ones are scaled
    // down to fit by the browser.
    constexpr std::uint32_t kFitWidth = 1112, kFitHeight = 1100;
    const std::uint32_t k =
        std::max<std::uint32_t>(1, std::min(kFitWidth / size->width, kFitHeight / size->height));
    s += " width=\"" + std::to_string(size->width * k) + "\" height=\"" +
         std::to_string(size->height * k) + "\"";
    if (k > 1) s += " class=\"pixelated\"";
  }
  s += "><figcaption>";
  if (size) {
    s += std::to_string(size->width) + " &#215; " + std::to_string(size->height) + " px &#183; ";
  }
  s += bytes_text(static_cast<double>(png.size())) + " PNG</figcaption></figure></section>";
  return s;
}

using Curve = std::vector<std::pair<double, double>>;

// A [[t, value], ...] field's finite points; malformed entries are skipped.
Curve curve_at(const json& r, const char* key) {
  Curve curve;
  if (const json* c = field(r, key); c != nullptr && c->is_array()) {
    for (const json& p : *c) {
      if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number()) continue;
      const double t = p[0].get<double>(), v = p[1].get<double>();
      if (std::isfinite(t) && std::isfinite(v)) curve.emplace_back(t, v);
    }
  }
  return curve;
}

// The samples of `curve` (t, value) as (distance, value), each with the distance driven at the
// same time (`distance`, (t, metres)); a sample without one is left out.
Curve against_distance(const Curve& curve, Curve distance) {
  auto earlier = [](const std::pair<double, double>& a, const std::pair<double, double>& b) {
    return a.first < b.first;
  };
  std::stable_sort(distance.begin(), distance.end(), earlier);
  constexpr double kSameTime = 1e-6;  // s: the same sample, written twice
  Curve out;
  out.reserve(curve.size());
  for (const auto& [t, v] : curve) {
    const auto it =
        std::lower_bound(distance.begin(), distance.end(), std::pair{t - kSameTime, 0.0}, earlier);
    if (it != distance.end() && it->first <= t + kSameTime) out.emplace_back(it->second, v);
  }
  return out;
}

// The x axis of a coverage plot: a quantity in `unit`, labelled in `big_unit` (`big_factor`
// units each) once the axis reaches `big_from`.
struct CoverageAxis {
  const char* name;
  const char* unit;
  const char* big_unit;
  double big_from;
  double big_factor;
};

constexpr CoverageAxis kTimeAxis{"sim time", "s", "min", 600.0, 60.0};
constexpr CoverageAxis kDistanceAxis{"distance driven", "m", "km", 2000.0, 1000.0};

// A coverage card: its id, title and note, what it says without samples, its SVG's label and
// its curves' ids.
struct CoverageCard {
  const char* id;
  const char* title;
  const char* note;
  const char* no_samples;
  const char* svg_label;
  const char* curve_id;
  const char* observed_id;
};

// The card with its plot: `curve` (x, coverage) solid over a light fill, `observed` dashed on
// the same axes, the 99 % target. The x axis runs from 0 (or the first sample) to the last
// sample or `x_end` (where the mission ended), whichever is further.
std::string coverage_card(const CoverageCard& card, const Curve& curve, const Curve& observed,
                          const CoverageAxis& axis, std::optional<double> x_end) {
  std::string s = std::string("<section class=\"card\" id=\"") + card.id + "\"><h2>" + card.title +
                  "</h2><div class=\"note\">" + card.note + "</div>";
  if (curve.empty()) {
    s += std::string("<div class=\"empty\">") + card.no_samples + "</div></section>";
    return s;
  }
  constexpr double kW = 660, kH = 340, kLeft = 54, kRight = 18, kTop = 14, kBottom = 46;
  constexpr double kPw = kW - kLeft - kRight, kPh = kH - kTop - kBottom;
  double t_max = 0.0, v_max = 1.0;
  for (const auto& points : {&curve, &observed}) {
    for (const auto& [t, v] : *points) {
      t_max = std::max(t_max, t);
      v_max = std::max(v_max, v);
    }
  }
  if (x_end) t_max = std::max(t_max, *x_end);
  const bool big = t_max >= axis.big_from;
  const double unit = big ? axis.big_factor : 1.0;
  const double step = nice_step(t_max / unit, 6) * unit;
  // The plot ends where the mission did; ticks stop at the last step inside.
  const double x_max = t_max > 0.0 ? t_max : 1.0;
  const double y_max = v_max > 1.0 ? std::ceil(v_max * 10.0) / 10.0 : 1.0;
  double t_min = std::min(0.0, curve.front().first);
  if (!observed.empty()) t_min = std::min(t_min, observed.front().first);
  auto x_of = [&](double t) { return kLeft + (t - t_min) / (x_max - t_min) * kPw; };
  auto y_of = [&](double v) { return kTop + (1.0 - std::clamp(v, 0.0, y_max) / y_max) * kPh; };

  s += "<svg viewBox=\"0 0 " + coord(kW) + " " + coord(kH) + "\" role=\"img\" aria-label=\"" +
       card.svg_label + "\">";
  // Horizontal grid and y labels every 25 %.
  for (int k = 0; k * 0.25 <= y_max + 1e-9; ++k) {
    const double v = k * 0.25;
    const std::string y = coord(y_of(v));
    s += "<line x1=\"" + coord(kLeft) + "\" x2=\"" + coord(kLeft + kPw) + "\" y1=\"" + y +
         "\" y2=\"" + y + "\" stroke=\"" + (v == 0.0 ? "#9aa4b2" : "#e6e9ee") + "\"/>";
    s += "<text x=\"" + coord(kLeft - 8) + "\" y=\"" + coord(y_of(v) + 4) +
         "\" font-size=\"11.5\" fill=\"#687385\" text-anchor=\"end\">" + fixed(v * 100.0, 0) +
         " %</text>";
  }
  // The issue's target, 99 %.
  if (y_max <= 1.0) {
    const std::string y = coord(y_of(0.99));
    s += "<line x1=\"" + coord(kLeft) + "\" x2=\"" + coord(kLeft + kPw) + "\" y1=\"" + y +
         "\" y2=\"" + y + "\" stroke=\"#15803d\" stroke-dasharray=\"4 4\" stroke-width=\"1\"/>";
    s += "<text x=\"" + coord(kLeft + 6) + "\" y=\"" + coord(y_of(0.99) + 13) +
         "\" font-size=\"11\" fill=\"#15803d\">99 % target</text>";
  }
  // x ticks and labels.
  for (int k = 0; k * step <= x_max + 1e-9; ++k) {
    const double t = k * step;
    const std::string x = coord(x_of(t));
    s += "<line x1=\"" + x + "\" x2=\"" + x + "\" y1=\"" + coord(kTop + kPh) + "\" y2=\"" +
         coord(kTop + kPh + 5) + "\" stroke=\"#9aa4b2\"/>";
    s += "<text x=\"" + x + "\" y=\"" + coord(kTop + kPh + 19) +
         "\" font-size=\"11.5\" fill=\"#687385\" text-anchor=\"middle\">" +
         tick_label(t / unit, step / unit) + "</text>";
  }
  s += "<text x=\"" + coord(kLeft + kPw / 2) + "\" y=\"" + coord(kH - 6) +
       "\" font-size=\"12\" fill=\"#1b2230\" text-anchor=\"middle\">" + axis.name + " (" +
       (big ? axis.big_unit : axis.unit) + ")</text>";
  s += "<text transform=\"translate(13 " + coord(kTop + kPh / 2) +
       ") rotate(-90)\" font-size=\"12\" fill=\"#1b2230\" text-anchor=\"middle\">coverage</text>";

  auto points_of = [&](const Curve& c) {
    std::string p;
    p.reserve(c.size() * 12);
    for (const auto& [t, v] : c) {
      if (!p.empty()) p += ' ';
      p += coord(x_of(t));
      p += ',';
      p += coord(y_of(v));
    }
    return p;
  };
  const std::string points = points_of(curve);
  const std::string base = coord(y_of(0.0));
  s += "<polygon fill=\"#2563eb\" fill-opacity=\"0.10\" points=\"" +
       coord(x_of(curve.front().first)) + "," + base + " " + points + " " +
       coord(x_of(curve.back().first)) + "," + base + "\"/>";
  s += std::string("<polyline id=\"") + card.curve_id +
       "\" fill=\"none\" stroke=\"#2563eb\" stroke-width=\"2.2\" stroke-linejoin=\"round\" "
       "stroke-linecap=\"round\" points=\"" +
       points + "\"/>";
  if (!observed.empty()) {
    s += std::string("<polyline id=\"") + card.observed_id +
         "\" fill=\"none\" stroke=\"#d97706\" stroke-width=\"1.6\" stroke-dasharray=\"5 3\" "
         "stroke-linejoin=\"round\" points=\"" +
         points_of(observed) + "\"/>";
  }
  const auto& [t_last, v_last] = curve.back();
  const double xl = x_of(t_last), yl = y_of(v_last);
  s += "<circle cx=\"" + coord(xl) + "\" cy=\"" + coord(yl) +
       "\" r=\"4\" fill=\"#2563eb\" stroke=\"#fff\" stroke-width=\"1.5\"/>";
  s += "<text x=\"" + coord(std::min(xl, kLeft + kPw - 4)) + "\" y=\"" + coord(yl + 20) +
       "\" font-size=\"12.5\" font-weight=\"600\" fill=\"#1b2230\" text-anchor=\"end\">" +
       fixed(v_last * 100.0, 1) + " %</text>";
  s += "</svg><div class=\"note\">" + grouped(curve.size()) + " samples";
  if (!observed.empty()) {
    s += " &#183; solid: known in the map; dashed: measured by the sensor, placed with the true "
         "pose";
  }
  s += "</div></section>";
  return s;
}

std::string coverage_part(const json& r) {
  // What the sensor measured placed with the true pose (a simulated mission): drawn dashed, so
  // that the gap to the map's curve shows when drift began to cost coverage.
  static constexpr CoverageCard kCard{"coverage",
                                      "Coverage over time",
                                      "Explored share of the reachable area against simulated time",
                                      "no coverage samples",
                                      "coverage over time",
                                      "coverage-curve",
                                      "observed-curve"};
  return coverage_card(kCard, curve_at(r, "coverage_curve"), curve_at(r, "observed_coverage_curve"),
                       kTimeAxis, number_at(r, "sim_time_s"));
}

// The same against the distance driven (report.json `distance_curve`: the distance at the
// coverage curves' sample times). A report without one (an older build): no card.
std::string distance_part(const json& r) {
  const json* d = field(r, "distance_curve");
  if (d == nullptr || !d->is_array()) return {};
  static constexpr CoverageCard kCard{
      "coverage-distance",
      "Coverage against distance driven",
      "Explored share of the reachable area against the distance the robot drove",
      "no distance samples",
      "coverage against distance driven",
      "coverage-distance-curve",
      "observed-distance-curve"};
  const Curve distance = curve_at(r, "distance_curve");
  return coverage_card(kCard, against_distance(curve_at(r, "coverage_curve"), distance),
                       against_distance(curve_at(r, "observed_coverage_curve"), distance),
                       kDistanceAxis, number_at(r, "distance_m"));
}

// "1,234 s / 812 m": a time and a distance, a dash for either that is missing (a threshold
// never reached).
std::string time_and_distance(std::optional<double> t, std::optional<double> d) {
  if (!t && !d) return kDash;
  return (t ? quantity(*t) + " s" : std::string(kDash)) + " / " +
         (d ? quantity(*d) + " m" : std::string(kDash));
}

// A threshold's cell in the efficiency table: the time, the distance under it; a dash for a
// threshold never reached.
std::string reached_cell(std::optional<double> t, std::optional<double> d) {
  if (!t && !d) return kDash;
  return (t ? quantity(*t) + " s" : std::string(kDash)) + "<div class=\"note\">" +
         (d ? quantity(*d) + " m" : std::string(kDash)) + "</div>";
}

// How fast the mission covered the ground (report.json `efficiency`): the sim time and the
// distance driven until the coverage, and the observed coverage, first reached 50, 90 and
// 99 %; the mission's end against the time it took to observe 99 %. A report without it (an
// older build, a recording mapped offline): no card.
std::string efficiency_part(const json& r) {
  const json* e = field(r, "efficiency");
  if (e == nullptr || !e->is_object()) return {};
  std::string s =
      "<section class=\"card\" id=\"efficiency\"><h2>Efficiency</h2><div class=\"note\">Sim "
      "time (and under it the distance driven) until the share of the reachable area first "
      "reached 50, 90 and 99 %</div>";
  s += "<table class=\"efficiency\"><thead><tr><th>Share</th><th>T50</th><th>T90</th><th>T99</th>"
       "</tr></thead><tbody>";
  static constexpr std::pair<const char*, const char*> kRows[] = {
      {"coverage", "coverage"}, {"observed_coverage", "observed coverage"}};
  static constexpr std::pair<const char*, const char*> kColumns[] = {
      {"t50_s", "distance_t50_m"}, {"t90_s", "distance_t90_m"}, {"t99_s", "distance_t99_m"}};
  const json nothing;  // a row missing: every number in it missing
  for (const auto& [key, name] : kRows) {
    const json* row = field(*e, key);
    const json& values = row != nullptr ? *row : nothing;
    s += std::string("<tr id=\"efficiency-") + key + "\"><td>" + name + "</td>";
    for (const auto& [t_key, d_key] : kColumns) {
      s += "<td>" + reached_cell(number_at(values, t_key), number_at(values, d_key)) + "</td>";
    }
    s += "</tr>";
  }
  s += "</tbody></table>";
  const auto ratio = number_at(*e, "end_over_t99_observed");
  s += "<div class=\"note\" id=\"efficiency-end\" style=\"margin-top:12px\">Mission end: " +
       time_and_distance(number_at(*e, "end_s"), number_at(*e, "end_distance_m")) +
       " &#183; end / T99 (observed): " + (ratio ? fixed(*ratio, 2) : std::string(kDash)) +
       "</div></section>";
  return s;
}

struct StepTiming {
  std::string name;  // as in the report (escaped when written)
  std::optional<double> mean, p95, max;
  std::optional<double> count;
  double total_ms() const { return mean && count ? *mean * *count : 0.0; }
};

std::vector<StepTiming> steps_of(const json& r) {
  std::vector<StepTiming> out;
  const json* steps = field(r, "steps");
  if (steps == nullptr || !steps->is_object()) return out;
  for (const auto& [name, v] : steps->items()) {
    out.push_back({name, number_at(v, "mean_ms"), number_at(v, "p95_ms"), number_at(v, "max_ms"),
                   number_at(v, "count")});
  }
  // What the mission spent most time on first.
  std::stable_sort(out.begin(), out.end(), [](const StepTiming& a, const StepTiming& b) {
    return a.total_ms() > b.total_ms();
  });
  return out;
}

std::string ms_cell(const std::optional<double>& v) {
  return v ? milliseconds(*v) + " ms" : std::string(kDash);
}

std::string timing_part(const json& r) {
  const std::vector<StepTiming> steps = steps_of(r);
  std::string s =
      "<section class=\"card\" id=\"timing\"><h2>Time per process</h2><div class=\"note\">Wall "
      "time of each process per call, sorted by the total it took</div>";
  if (steps.empty()) {
    s += "<div class=\"empty\">no timing data</div></section>";
    return s;
  }
  // Bar chart: p95 (light) behind mean (solid), max as a tick; the scale ends at the largest
  // p95, so one rare spike does not flatten every bar (a max beyond it is drawn at the edge).
  double scale = 0.0;
  for (const StepTiming& t : steps)
    scale = std::max({scale, t.p95.value_or(0.0), t.mean.value_or(0.0)});
  if (!(scale > 0.0)) scale = 1.0;
  const double step = nice_step(scale, 5);
  scale = std::ceil(scale / step - 1e-9) * step;
  constexpr double kW = 1100, kLabel = 190, kValues = 280, kRow = 28, kTop = 8, kAxis = 26;
  const double plot_w = kW - kLabel - kValues;
  const double h = kTop + kRow * static_cast<double>(steps.size()) + kAxis;
  auto x_of = [&](double ms) { return kLabel + std::clamp(ms / scale, 0.0, 1.0) * plot_w; };

  s += "<div class=\"legend\"><span><i style=\"background:#2563eb\"></i>mean</span><span><i "
       "style=\"background:#bfd3fb\"></i>95th percentile</span><span><i "
       "style=\"background:#1b2230;width:3px\"></i>max</span></div>";
  s += "<svg viewBox=\"0 0 " + coord(kW) + " " + coord(h) +
       "\" role=\"img\" aria-label=\"time per process\">";
  for (int k = 0; k * step <= scale + 1e-9; ++k) {
    const double v = k * step;
    const std::string x = coord(x_of(v));
    s += "<line x1=\"" + x + "\" x2=\"" + x + "\" y1=\"" + coord(kTop - 4) + "\" y2=\"" +
         coord(h - kAxis + 2) + "\" stroke=\"#e6e9ee\"/>";
    s += "<text x=\"" + x + "\" y=\"" + coord(h - 8) +
         "\" font-size=\"11.5\" fill=\"#687385\" text-anchor=\"middle\">" + tick_label(v, step) +
         " ms</text>";
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const StepTiming& t = steps[k];
    const double y = kTop + kRow * static_cast<double>(k);
    const double yc = y + kRow / 2;
    s += "<text x=\"" + coord(kLabel - 12) + "\" y=\"" + coord(yc + 4.5) +
         "\" font-size=\"13\" fill=\"#1b2230\" text-anchor=\"end\">" + escape_html(t.name) +
         "</text>";
    if (t.p95) {
      s += "<rect x=\"" + coord(kLabel) + "\" y=\"" + coord(y + 5) + "\" width=\"" +
           coord(x_of(*t.p95) - kLabel) + "\" height=\"" + coord(kRow - 10) +
           "\" rx=\"3\" fill=\"#bfd3fb\"/>";
    }
    if (t.mean) {
      s += "<rect class=\"mean\" x=\"" + coord(kLabel) + "\" y=\"" + coord(y + 8) + "\" width=\"" +
           coord(std::max(1.0, x_of(*t.mean) - kLabel)) + "\" height=\"" + coord(kRow - 16) +
           "\" rx=\"2\" fill=\"#2563eb\"/>";
    }
    if (t.max) {
      const std::string x = coord(x_of(*t.max));
      s += "<line x1=\"" + x + "\" x2=\"" + x + "\" y1=\"" + coord(y + 4) + "\" y2=\"" +
           coord(y + kRow - 4) + "\" stroke=\"#1b2230\" stroke-width=\"2\"/>";
    }
    s += "<text x=\"" + coord(kLabel + plot_w + 14) + "\" y=\"" + coord(yc + 4.5) +
         "\" font-size=\"12\" fill=\"#687385\">" + ms_cell(t.mean) + " &#183; p95 " +
         ms_cell(t.p95) + (t.max && *t.max > scale ? " &#183; max " + ms_cell(t.max) : "") +
         "</text>";
  }
  s += "</svg>";

  double all_ms = 0.0;
  for (const StepTiming& t : steps) all_ms += t.total_ms();
  s += "<table><thead><tr><th>Process</th><th>Calls</th><th>Mean</th><th>p95</th><th>Max</th>"
       "<th>Total</th><th>Share</th></tr></thead><tbody>";
  for (const StepTiming& t : steps) {
    const double share = all_ms > 0.0 ? t.total_ms() / all_ms : 0.0;
    s += "<tr><td>" + escape_html(t.name) + "</td><td>" +
         (t.count ? grouped(static_cast<std::uint64_t>(std::max(0.0, *t.count))) : kDash) +
         "</td><td>" + ms_cell(t.mean) + "</td><td>" + ms_cell(t.p95) + "</td><td>" +
         ms_cell(t.max) + "</td><td>" +
         (t.mean && t.count ? duration(t.total_ms() / 1000.0) : std::string(kDash)) +
         "</td><td class=\"share\"><div class=\"meter\"><i style=\"width:" +
         fixed(share * 100.0, 1) + "%\"></i></div><span>" + fixed(share * 100.0, 1) +
         " %</span></td></tr>";
  }
  s += "</tbody></table></section>";
  return s;
}

std::string checksum_text(const json* c) {
  if (c == nullptr || c->is_null()) return kDash;
  if (c->is_number_unsigned() || (c->is_number_integer() && c->get<std::int64_t>() >= 0)) {
    const auto v = c->get<std::uint64_t>();
    char buf[24];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return std::string(buf) + "<div class=\"note\">" + std::to_string(v) + "</div>";
  }
  return escape_html(c->is_string() ? c->get<std::string>() : c->dump());
}

std::string memory_part(const json& r) {
  const json empty = json::object();
  const json* m = field(r, "map");
  const json& map = m != nullptr && m->is_object() ? *m : empty;
  const auto known = number_at(map, "known_cells");
  const auto bytes = number_at(map, "memory_bytes");
  const auto per_cell = number_at(map, "bytes_per_known_cell");
  std::string s =
      "<section class=\"card\" id=\"memory\"><h2>Memory</h2><div class=\"note\">What the map "
      "storage holds at the end</div><div class=\"memgrid\">";
  auto box = [&](const char* label, const std::string& value, const char* unit) {
    s += std::string("<div><div class=\"label\">") + label + "</div><div class=\"value\">" + value;
    if (unit != nullptr && value != kDash)
      s += std::string("<span class=\"unit\">") + unit + "</span>";
    s += "</div></div>";
  };
  box("Storage", bytes ? bytes_text(*bytes) : kDash, nullptr);
  box("Known cells", known ? grouped(static_cast<std::uint64_t>(std::max(0.0, *known))) : kDash,
      nullptr);
  box("Per known cell", per_cell ? fixed(*per_cell, 2) : kDash, "B");
  box("Raw bytes", bytes ? grouped(static_cast<std::uint64_t>(std::max(0.0, *bytes))) : kDash, "B");
  s += "</div>";
  if (per_cell && *per_cell > 0.0) {
    // Against the 8 bytes a cell's two float32 values take: how much is structure.
    constexpr double kPayload = 8.0;
    s += "<div style=\"margin-top:14px\"><div class=\"label\">Values vs. structure</div>";
    s += "<div class=\"meter\"><i style=\"width:" +
         fixed(std::min(1.0, kPayload / *per_cell) * 100.0, 1) +
         "%\"></i></div><div class=\"note\">";
    if (*per_cell >= kPayload) {
      s += "8 B of height and variance a known cell, " + fixed(*per_cell - kPayload, 2) +
           " B of structure (" + fixed((1.0 - kPayload / *per_cell) * 100.0, 1) + " %)";
    } else {
      s += "below the 8 B of two float32 values a cell: quantised storage";
    }
    s += "</div></div>";
  }
  s += "<div style=\"margin-top:14px\"><div class=\"label\">Content checksum</div><div "
       "class=\"mono\" id=\"checksum\">" +
       checksum_text(field(map, "checksum")) + "</div></div></section>";
  return s;
}

// Where coverage was lost (report.json `missed_regions`, a simulated mission's ground truth):
// the largest regions the robot could have reached that the map never saw. Absent (a recorded
// stream mapped offline has no ground truth): no card.
std::string missed_part(const json& r) {
  const json* regions = field(r, "missed_regions");
  if (regions == nullptr || !regions->is_array()) return {};
  const auto missed = number_at(r, "missed_area_m2");
  std::string s =
      "<section class=\"card\" id=\"missed\"><h2>Where coverage was lost</h2><div "
      "class=\"note\">Reachable ground the map never saw";
  if (missed) s += ": " + quantity(*missed) + " m&#178; in all";
  s += ", the largest regions (world frame)</div>";
  // The missed ground the sensor did measure was explored: the drifting estimate drew it
  // elsewhere. What it never measured is what exploration left.
  const auto missed_observed = number_at(r, "missed_observed_area_m2");
  if (missed && missed_observed && *missed > 0.0) {
    s += "<div class=\"note\" id=\"missed-split\">Of that, " + quantity(*missed_observed) +
         " m&#178; the sensor measured (explored, but the drifting pose drew it elsewhere) and " +
         quantity(std::max(0.0, *missed - *missed_observed)) + " m&#178; it never measured.</div>";
  }
  // What the sensor measured placed with the true pose: the share of the reachable area the
  // robot explored whatever the drift; the gap to the coverage is the map's displacement.
  if (const auto observed = number_at(r, "observed_coverage")) {
    s += "<div class=\"note\" id=\"observed\">Measured by the sensor, placed with the true pose: " +
         fixed(*observed * 100.0, 1) + " % of the reachable area";
    if (const json* loc = field(r, "localization")) {
      const auto err = number_at(*loc, "position_error_m");
      const auto max_err = number_at(*loc, "max_position_error_m");
      if (err && max_err) {
        s += ". The localization's estimate ended " + fixed(*err, 2) + " m off (at most " +
             fixed(*max_err, 2) + " m)";
      }
    }
    s += ".</div>";
  }
  if (regions->empty()) {
    s += "<div class=\"empty\">none: every reachable cell was seen</div></section>";
    return s;
  }
  s += "<table><thead><tr><th>Centre x</th><th>Centre y</th><th>Area</th><th>Measured by the "
       "sensor</th><th>Extent</th></tr></thead><tbody>";
  for (const json& g : *regions) {
    if (!g.is_object()) continue;
    const auto x = number_at(g, "x"), y = number_at(g, "y"), area = number_at(g, "area_m2");
    const auto seen = number_at(g, "observed_area_m2");
    std::string extent = kDash;
    const json* b = field(g, "bounds_m");
    if (b != nullptr && b->is_array() && b->size() == 4 &&
        std::all_of(b->begin(), b->end(), [](const json& v) { return v.is_number(); })) {
      extent = fixed((*b)[2].get<double>() - (*b)[0].get<double>(), 1) + " &#215; " +
               fixed((*b)[3].get<double>() - (*b)[1].get<double>(), 1) + " m";
    }
    s += "<tr><td>" + (x ? fixed(*x, 1) : std::string(kDash)) + "</td><td>" +
         (y ? fixed(*y, 1) : std::string(kDash)) + "</td><td>" +
         (area ? fixed(*area, 1) + " m&#178;" : std::string(kDash)) + "</td><td>" +
         (seen ? fixed(*seen, 1) + " m&#178;" : std::string(kDash)) + "</td><td>" + extent +
         "</td></tr>";
  }
  s += "</tbody></table></section>";
  return s;
}

// A mapping run's page (`burrow map`: the report has a source and counts of clouds read): what
// was read, what the points became, the map's extent and the sensor's path on it.
std::string mapping_header_part(const json& r) {
  const auto source = text_at(r, "source");
  std::string s = "<header class=\"top\" id=\"summary\"><div class=\"wrap\">";
  s += "<div class=\"eyebrow\">burrow &#183; mapping report</div>";
  s += "<h1>" + (source ? escape_html(*source) : std::string("unnamed source")) + "</h1>";
  s += "<div class=\"chips\">";
  s += chip("robot", text_at(r, "robot"));
  s += chip("storage", text_at(r, "storage"));
  const auto resolution = number_at(r, "resolution_m");
  s += chip("resolution", resolution
                              ? std::optional<std::string>(quantity(*resolution * 100.0) + " cm")
                              : std::nullopt);
  s += chip("noise", text_at(r, "noise"));
  s += "</div></div></header>";
  return s;
}

std::string mapping_key_numbers(const json& r) {
  const auto read = number_at(r, "clouds_read");
  const auto skipped = number_at(r, "clouds_skipped");
  const json empty = json::object();
  const json* p = field(r, "points");
  const json& points = p != nullptr && p->is_object() ? *p : empty;
  const auto points_read = number_at(points, "read");
  const auto used = number_at(points, "used");
  const auto area = number_at(r, "known_area_m2");
  const auto wall = number_at(r, "wall_time_s");
  const auto count = [](const std::optional<double>& v) {
    return v ? grouped(static_cast<std::uint64_t>(std::max(0.0, *v))) : std::string(kDash);
  };
  std::string s = "<div class=\"wrap\"><div class=\"kpis\">";
  s += kpi("Frames read", count(read), nullptr,
           skipped ? count(skipped) + " skipped" : std::string());
  s += kpi("Points", count(points_read), nullptr,
           used && points_read && *points_read > 0.0
               ? fixed(*used / *points_read * 100.0, 1) + " % used"
               : std::string());
  s += kpi("Known area", or_dash(area, quantity), "m&#178;", "");
  s += kpi("Wall time", or_dash(wall, duration_html), nullptr,
           wall && read && *read > 0.0 ? milliseconds(*wall * 1000.0 / *read) + " ms a frame"
                                       : std::string());
  s += "</div>";
  return s;
}

std::string extent_part(const json& r) {
  std::string s =
      "<section class=\"card\" id=\"extent\"><h2>Extent</h2><div class=\"note\">The box of "
      "the known cells, map frame</div>";
  const json* b = field(r, "bounds_cells");
  const auto resolution = number_at(r, "resolution_m");
  if (b == nullptr || !b->is_array() || b->size() != 4 || !resolution) {
    return s + "<div class=\"empty\">no known cell</div></section>";
  }
  double v[4];
  for (std::size_t k = 0; k < 4; ++k) {
    if (!(*b)[k].is_number()) return s + "<div class=\"empty\">no known cell</div></section>";
    v[k] = (*b)[k].get<double>() * *resolution;
  }
  s += "<table><tr><th>x from</th><th>x to</th><th>y from</th><th>y to</th><th>size</th></tr>";
  s += "<tr><td>" + fixed(v[0], 2) + " m</td><td>" + fixed(v[2], 2) + " m</td><td>" +
       fixed(v[1], 2) + " m</td><td>" + fixed(v[3], 2) + " m</td><td>" + fixed(v[2] - v[0], 2) +
       " &#215; " + fixed(v[3] - v[1], 2) + " m</td></tr></table></section>";
  return s;
}

std::string points_part(const json& r) {
  const json* p = field(r, "points");
  std::string s =
      "<section class=\"card\" id=\"points\"><h2>Points</h2><div class=\"note\">What the "
      "surface filter made of the points read (each point counted once, by the first test it "
      "failed)</div>";
  if (p == nullptr || !p->is_object()) return s + "<div class=\"empty\">no counts</div></section>";
  static constexpr std::pair<const char*, const char*> kRows[] = {
      {"read", "read"},
      {"non_finite", "not finite"},
      {"out_of_range", "outside the sensor's range"},
      {"above_clearance", "above the robot's clearance (ceiling)"},
      {"outside_map", "outside the map"},
      {"over_free_space", "over free space (the lidar's test)"},
      {"above_cell_floor", "above the cell's lowest point"},
      {"above_map_surface", "above the map's surface"},
      {"used", "used"},
      {"cell_measurements", "cell measurements fused"}};
  s += "<table><tr><th style=\"text-align:left\">points</th><th>count</th></tr>";
  for (const auto& [key, label] : kRows) {
    const auto v = number_at(*p, key);
    s += std::string("<tr><td style=\"text-align:left\">") + label + "</td><td>" +
         (v ? grouped(static_cast<std::uint64_t>(std::max(0.0, *v))) : std::string(kDash)) +
         "</td></tr>";
  }
  s += "</table></section>";
  return s;
}

std::string skipped_part(const json& r) {
  const json* list = field(r, "skipped");
  if (list == nullptr || !list->is_array() || list->empty()) return "";
  std::string s =
      "<section class=\"card\" id=\"skipped\"><h2>Skipped frames</h2><table><tr><th>frame</"
      "th><th style=\"text-align:left\">why</th></tr>";
  for (const json& e : *list) {
    if (!e.is_object()) continue;
    s += "<tr><td>" + text_at(e, "frame").value_or(kDash) +
         "</td><td style=\"text-align:left;"
         "white-space:normal\">" +
         escape_html(text_at(e, "error").value_or("")) + "</td></tr>";
  }
  s += "</table></section>";
  return s;
}

bool is_mapping_report(const json& r) {
  return field(r, "source") != nullptr && field(r, "clouds_read") != nullptr;
}

std::string render_mapping_html(const json& report, const std::vector<std::uint8_t>& map_png) {
  std::string title = "burrow map";
  if (const auto source = text_at(report, "source")) title += " · " + *source;
  std::string s;
  s.reserve(map_png.size() * 4 / 3 + 32 * 1024);
  s += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">"
       "<title>" +
       escape_html(title) + "</title><style>" + kStyle + "</style></head><body>";
  s += mapping_header_part(report);
  s += mapping_key_numbers(report);
  s += map_part(map_png,
                "Hillshaded elevation with the sensor's positions (red) and the "
                "frontiers left (orange)");
  s += "<div class=\"row\">" + extent_part(report) + memory_part(report) + "</div>";
  s += points_part(report);
  s += skipped_part(report);
  s += timing_part(report);
  s += "<footer>Generated by burrow from report.json &#183; self-contained page, no external "
       "resources</footer></div></body></html>\n";
  return s;
}

}  // namespace

std::string render_report_html(const json& report, const std::vector<std::uint8_t>& map_png) {
  if (is_mapping_report(report)) return render_mapping_html(report, map_png);
  const auto world = text_at(report, "world");
  const auto robot = text_at(report, "robot");
  std::string title = "burrow mission";
  if (world) title += " · " + *world;
  if (robot) title += " · " + *robot;

  std::string s;
  s.reserve(map_png.size() * 4 / 3 + 64 * 1024);
  s += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">"
       "<title>" +
       escape_html(title) + "</title><style>" + kStyle + "</style></head><body>";
  s += header_part(report);
  s += key_numbers(report);
  s += map_part(map_png);
  s += "<div class=\"row\">" + coverage_part(report) + memory_part(report) + "</div>";
  // Coverage against the distance driven and how fast it rose: reports of older builds have
  // neither.
  if (std::string row = distance_part(report) + efficiency_part(report); !row.empty())
    s += "<div class=\"row\">" + row + "</div>";
  s += missed_part(report);
  s += timing_part(report);
  s += "<footer>Generated by burrow from report.json &#183; self-contained page, no external "
       "resources</footer></div></body></html>\n";
  return s;
}

void write_report_html(const std::filesystem::path& path, const json& report,
                       const std::vector<std::uint8_t>& map_png) {
  const std::string html = render_report_html(report, map_png);
  io::write_file_atomically(path, html.data(), html.size(), "write_report_html");
}

}  // namespace burrow::report
