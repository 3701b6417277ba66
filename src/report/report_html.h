#pragma once

// The mission report page: one self-contained HTML file (inline CSS, the map picture as a base64
// data URI, plots as inline SVG; nothing fetched from anywhere) made from a mission's
// report.json, for a person to look at after `burrow explore`.
//
// Parts, each with a stable id so that tests and scripts can find them:
//   id="summary"   world, robot, storage, seed, termination and the key numbers
//   id="map"       the map picture
//   id="coverage"  coverage over sim time (SVG; the curve is <polyline id="coverage-curve">,
//                  the observed coverage <polyline id="observed-curve">)
//   id="coverage-distance"  the same against the distance driven (<polyline
//                  id="coverage-distance-curve">, id="observed-distance-curve"); only when the
//                  report has a `distance_curve`
//   id="efficiency"  time and distance to 50, 90 and 99 % coverage, the end against T99; only
//                  when the report has `efficiency`
//   id="timing"    per-process timing: bar chart (SVG) and table
//   id="memory"    known cells, bytes, bytes per known cell, checksum
//
// A mapping run's report (`burrow map`: it has `source` and `clouds_read`) gets a mapping page
// instead, with the parts id="summary" (source, robot, storage, resolution, noise model and the
// frames, points, known area and time per frame), id="map" (the sensor's positions drawn on
// it), id="extent" (the known cells' box in metres), id="memory", id="points" (what the surface
// filter made of the points), id="skipped" (frames skipped and why; only when there are any)
// and id="timing".
//
// The report is read leniently: a missing or mistyped field shows as a dash, so that a page can
// always be written, even for a mission that ended early. Every string taken from the report is
// HTML-escaped.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace burrow::report {

/// The page. `map_png` is the bytes of a PNG file (empty: the map part says there is none).
std::string render_report_html(const nlohmann::json& report,
                               const std::vector<std::uint8_t>& map_png);

/// Renders and writes the page atomically (io::AtomicFileWriter). Throws std::runtime_error
/// naming the file on I/O failure.
void write_report_html(const std::filesystem::path& path, const nlohmann::json& report,
                       const std::vector<std::uint8_t>& map_png);

/// Building blocks, exposed for tests.
/// & < > " ' replaced by entities: safe in text and in quoted attribute values.
std::string escape_html(std::string_view text);
/// RFC 4648 base64 with padding.
std::string base64_encode(std::span<const std::uint8_t> bytes);

}  // namespace burrow::report
