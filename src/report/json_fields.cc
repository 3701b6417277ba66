#include "burrow/report/json_fields.h"

namespace burrow::report {

FieldError::FieldError(std::string path, std::string problem)
    : std::invalid_argument(path.empty() ? problem : path + ": " + problem),
      path_(std::move(path)),
      problem_(std::move(problem)) {}

FieldError FieldError::under(const std::string& key) const {
  return FieldError(path_.empty() ? key : key + "." + path_, problem_);
}

std::string expected_but_got(const std::string& what, const nlohmann::json& value) {
  constexpr std::size_t kShown = 40;
  std::string shown = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (shown.size() > kShown) shown = shown.substr(0, kShown) + "...";
  return "expected " + what + ", got " + shown;
}

void require_object(const nlohmann::json& j) {
  if (!j.is_object()) throw FieldError("", expected_but_got("an object", j));
}

}  // namespace burrow::report
