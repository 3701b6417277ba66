#pragma once

// Typed reads of the fields of a JSON object, for the from_json functions of the files burrow
// reads back (resume.json): a missing key, a value of another type, an integer out of the
// type's range or a value the field's parser refuses throws FieldError, which names the key by
// its path from the document's root ("mission.seed"), however deep the error happened.
//
//   void from_json(const nlohmann::json& j, Pose& p) {
//     p.x = report::field<double>(j, "x");
//     p.label = report::field_or<std::string>(j, "label", "");
//   }
//   report::field<Pose>(doc, "pose");  // "pose.x: missing", "pose.x: expected a number, got "a""

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace burrow::report {

/// A field that is missing or holds what it must not. what(): "<path>: <problem>".
class FieldError : public std::invalid_argument {
 public:
  /// `path` empty: the value the caller named itself (an object expected, another found).
  FieldError(std::string path, std::string problem);
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }
  /// The same problem one level further down: `key` before the path.
  FieldError under(const std::string& key) const;

 private:
  std::string path_;
  std::string problem_;
};

/// "expected <what>, got <the value, shortened>".
std::string expected_but_got(const std::string& what, const nlohmann::json& value);

/// Throws FieldError with an empty path unless `j` is an object.
void require_object(const nlohmann::json& j);

/// `v` as a bool, an integer type (in its range), a floating-point number or a string; throws
/// std::invalid_argument saying what was expected and what was found.
template <class T>
T scalar_value(const nlohmann::json& v) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw std::invalid_argument(expected_but_got("true or false", v));
    return v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    using Limits = std::numeric_limits<T>;
    if (!v.is_number_integer()) throw std::invalid_argument(expected_but_got("an integer", v));
    bool fits = false;
    if (v.is_number_unsigned()) {
      fits = v.get<std::uint64_t>() <= static_cast<std::uint64_t>(Limits::max());
    } else if (const std::int64_t x = v.get<std::int64_t>(); x >= 0) {
      fits = static_cast<std::uint64_t>(x) <= static_cast<std::uint64_t>(Limits::max());
    } else {
      fits = std::is_signed_v<T> && x >= static_cast<std::int64_t>(Limits::min());
    }
    if (!fits) {
      throw std::invalid_argument(expected_but_got("an integer in [" +
                                                       std::to_string(Limits::min()) + ", " +
                                                       std::to_string(Limits::max()) + "]",
                                                   v));
    }
    return v.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw std::invalid_argument(expected_but_got("a number", v));
    return v.get<T>();
  } else {
    static_assert(std::is_same_v<T, std::string>, "scalar_value: bool, integer, number, string");
    if (!v.is_string()) throw std::invalid_argument(expected_but_got("a string", v));
    return v.get<std::string>();
  }
}

/// `parse(object[key])`. A missing key is a FieldError naming it; so is anything parse throws:
/// a FieldError from within gets `key.` before its path, another std::invalid_argument or a
/// nlohmann::json::exception becomes the problem of `key`.
template <class Parse>
auto parse_field(const nlohmann::json& object, const std::string& key, Parse&& parse)
    -> decltype(parse(object)) {
  require_object(object);
  const auto it = object.find(key);
  if (it == object.end()) throw FieldError(key, "missing");
  try {
    return std::forward<Parse>(parse)(*it);
  } catch (const FieldError& e) {
    throw e.under(key);
  } catch (const std::invalid_argument& e) {
    throw FieldError(key, e.what());
  } catch (const nlohmann::json::exception& e) {
    throw FieldError(key, e.what());
  }
}

/// object[key] as T: a scalar (scalar_value) or a type with a from_json (nlohmann's get<T>).
template <class T>
T field(const nlohmann::json& object, const std::string& key) {
  return parse_field(object, key, [](const nlohmann::json& v) -> T {
    if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
      return scalar_value<T>(v);
    } else {
      return v.template get<T>();
    }
  });
}

/// field<T>, or nothing when the key is absent.
template <class T>
std::optional<T> optional_field(const nlohmann::json& object, const std::string& key) {
  require_object(object);
  if (!object.contains(key)) return std::nullopt;
  return field<T>(object, key);
}

/// field<T>, or `fallback` when the key is absent (a value of the wrong type is still refused).
template <class T>
T field_or(const nlohmann::json& object, const std::string& key, T fallback) {
  std::optional<T> v = optional_field<T>(object, key);
  return v ? std::move(*v) : std::move(fallback);
}

/// object[key] = *value, or no key when there is no value.
template <class T>
void set_optional(nlohmann::json& object, const std::string& key, const std::optional<T>& value) {
  if (value) object[key] = *value;
}

}  // namespace burrow::report
