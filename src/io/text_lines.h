#pragma once

// Walking a text line by line and splitting a line into words: what every text format burrow
// reads needs (the PLY header grammar here in io, the recorded-data parsers in recording/).

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace burrow::io {

/// Lines of a text, `\n` separated; a trailing `\r` is dropped (files written on Windows).
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  /// The next line (without its end), or nothing at the end of the text.
  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    std::string_view line = text_.substr(pos_, stop - pos_);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }
  /// 1-based number of the line next() returned last.
  std::size_t line_number() const { return line_number_; }
  /// Offset of the first byte after the line next() returned last.
  std::size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Words separated by blanks (spaces, tabs).
inline void split_words(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && is_space(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !is_space(line[k])) ++k;
    if (k > start) out.push_back(line.substr(start, k - start));
  }
}

inline bool is_blank(std::string_view line) {
  for (char c : line) {
    if (!is_space(c)) return false;
  }
  return true;
}

}  // namespace burrow::io
