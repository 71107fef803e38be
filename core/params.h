// Parameters declared once: every configurable value of trackbench (scenario keys, controller
// gains, trajectory shapes) is described by a ParamSpec with its type, unit, default, rule and
// meaning. The scenario loader validates against these specs and the reference documentation
// (docs/scenario-keys.md, `trackbench keys`) is generated from the same specs.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace trackbench {

enum class ParamType { kNumber, kInteger, kBool, kString, kNumberList, kNumberMatrix, kStringList };

using NumberList = std::vector<double>;
using NumberMatrix = std::vector<std::vector<double>>;
using StringList = std::vector<std::string>;
using ParamValue = std::variant<double, std::int64_t, bool, std::string, NumberList, NumberMatrix, StringList>;

const char* to_string(ParamType type);

// How far from the world origin a position may be given, in metres (docs/outputs.md, Limits):
// 10 km holds any floor or field a small robot runs on. Far beyond it the renderer drew a grid
// line per metre (a minute per frame at 1e6 m) and past 2^53 m its loop could not advance.
inline constexpr double kMaxWorldCoordinate_m = 1e4;

struct ParamSpec {
  std::string key;  // relative to its section, e.g. "k_rho"
  ParamType type = ParamType::kNumber;
  std::optional<ParamValue> default_value;  // empty: the key is required (unless optional)
  bool optional = false;                    // may be left out; then it has no value at all
  std::string unit;                         // "m", "rad/s", "" for dimensionless
  std::string doc;                          // what it does and what goes wrong if it is wrong

  // Rules. Numbers (and every element of a list or matrix) are always finite.
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  // allowed strings, empty: any non-empty string
  int length = -1;                   // exact list length / matrix rows, -1: any >= 1
  int max_length = -1;               // string lists: at most this many names, -1: any
  int row_length = -1;               // exact matrix row length, -1: any >= 1 (all rows equal)

  // Fluent construction, so a spec reads as one line in a table of specs.
  static ParamSpec number(std::string key, std::optional<double> def, std::string unit, std::string doc);
  static ParamSpec integer(std::string key, std::optional<std::int64_t> def, std::string doc);
  static ParamSpec boolean(std::string key, bool def, std::string doc);
  static ParamSpec string(std::string key, std::optional<std::string> def, std::string doc);
  static ParamSpec number_list(std::string key, std::optional<NumberList> def, std::string unit, std::string doc);
  static ParamSpec number_matrix(std::string key, std::optional<NumberMatrix> def, std::string unit, std::string doc);
  // Names (links, folders): each non-empty and distinct; the list may be empty ("none"); one
  // name alone may be written without brackets.
  static ParamSpec string_list(std::string key, std::optional<StringList> def, std::string doc);
  ParamSpec&& greater_than(double v) &&;
  ParamSpec&& at_least(double v) &&;
  ParamSpec&& less_than(double v) &&;
  ParamSpec&& at_most(double v) &&;
  ParamSpec&& one_of(std::vector<std::string> allowed) &&;
  // A position (or each element of one): in [-kMaxWorldCoordinate_m, kMaxWorldCoordinate_m].
  ParamSpec&& world_coordinate() &&;
  ParamSpec&& with_length(int n) &&;
  ParamSpec&& at_most_names(int n) &&;
  ParamSpec&& with_shape(int rows, int cols) &&;
  ParamSpec&& optional_key() &&;

  // "> 0", "in [0, 1]", "one of: a, b", "3 numbers" ... for messages and docs.
  std::string rule_text() const;
};

// Returns an error message ("expected a number > 0, got -0.2") or nothing if `value` satisfies
// the spec. The value's type must already be spec.type.
std::optional<std::string> check_value(const ParamSpec& spec, const ParamValue& value);

// Formats a value the way it would be written in YAML flow style.
std::string format_value(const ParamValue& value);

// Validated values of one section, every key of its spec list present (defaults filled in).
class ParamSet {
 public:
  void set(const std::string& key, ParamValue value) { values_[key] = std::move(value); }
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  void erase(const std::string& key) { values_.erase(key); }
  double number(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const NumberList& number_list(const std::string& key) const;
  const NumberMatrix& number_matrix(const std::string& key) const;
  const StringList& string_list(const std::string& key) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& at(const std::string& key) const;
  std::map<std::string, ParamValue> values_;
};

// A ParamSet with every default of `specs` (throws std::invalid_argument if one is required).
ParamSet defaults_of(const std::vector<ParamSpec>& specs);

// A rule across several keys of one section (for example Siegwart's k_alpha > k_rho). Returns
// "key: message" naming the key to blame, or an empty string when the set is consistent.
using ParamSetCheck = std::function<std::string(const ParamSet&)>;

}  // namespace trackbench
