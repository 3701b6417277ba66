#pragma once

// Helpers shared by the recorded-data parsers: walking a byte buffer line by line and splitting a
// line into words (io/text_lines.h, shared with io's PLY header grammar), reading numbers strictly
// (the whole word must be the number). Internal to burrow::recording.

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "burrow/io/text_lines.h"

namespace burrow::recording::detail {

inline std::string_view as_text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

using io::is_blank;
using io::is_space;
using io::LineReader;
using io::split_words;

/// The whole word as a number, or nothing ("1.5x", "", "0x10" are not numbers). "nan" and "inf"
/// are numbers (point clouds mark missing returns with them).
template <class T>
std::optional<T> parse_number(std::string_view word) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);  // from_chars refuses '+'
  T value{};
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, value);
  if (ec != std::errc() || ptr != end || word.empty()) return std::nullopt;
  return value;
}

/// Sizes from headers, multiplied without wrapping: nothing on overflow.
inline std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > UINT64_MAX / a) return std::nullopt;
  return a * b;
}
inline std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b) {
  if (b > UINT64_MAX - a) return std::nullopt;
  return a + b;
}

}  // namespace burrow::recording::detail
