#include "core/params.h"

#include <charconv>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace trackbench {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kNumber: return "number";
    case ParamType::kInteger: return "integer";
    case ParamType::kBool: return "boolean";
    case ParamType::kString: return "string";
    case ParamType::kNumberList: return "list of numbers";
    case ParamType::kNumberMatrix: return "list of lists of numbers";
    case ParamType::kStringList: return "list of names";
  }
  return "?";
}

ParamSpec ParamSpec::number(std::string key, std::optional<double> def, std::string unit, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kNumber;
  if (def) s.default_value = *def;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::integer(std::string key, std::optional<std::int64_t> def, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kInteger;
  if (def) s.default_value = *def;
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::boolean(std::string key, bool def, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kBool;
  s.default_value = def;
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::string(std::string key, std::optional<std::string> def, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kString;
  if (def) s.default_value = *def;
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::number_list(std::string key, std::optional<NumberList> def, std::string unit,
                                 std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kNumberList;
  if (def) s.default_value = *def;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::number_matrix(std::string key, std::optional<NumberMatrix> def, std::string unit,
                                   std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kNumberMatrix;
  if (def) s.default_value = *def;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}

ParamSpec ParamSpec::string_list(std::string key, std::optional<StringList> def, std::string doc) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = ParamType::kStringList;
  if (def) s.default_value = *def;
  s.doc = std::move(doc);
  return s;
}

ParamSpec&& ParamSpec::greater_than(double v) && {
  min = v;
  min_exclusive = true;
  return std::move(*this);
}
ParamSpec&& ParamSpec::at_least(double v) && {
  min = v;
  min_exclusive = false;
  return std::move(*this);
}
ParamSpec&& ParamSpec::less_than(double v) && {
  max = v;
  max_exclusive = true;
  return std::move(*this);
}
ParamSpec&& ParamSpec::at_most(double v) && {
  max = v;
  max_exclusive = false;
  return std::move(*this);
}
ParamSpec&& ParamSpec::world_coordinate() && {
  min = -kMaxWorldCoordinate_m;
  max = kMaxWorldCoordinate_m;
  min_exclusive = max_exclusive = false;
  return std::move(*this);
}
ParamSpec&& ParamSpec::one_of(std::vector<std::string> allowed) && {
  choices = std::move(allowed);
  return std::move(*this);
}
ParamSpec&& ParamSpec::with_length(int n) && {
  length = n;
  return std::move(*this);
}
ParamSpec&& ParamSpec::at_most_names(int n) && {
  max_length = n;
  return std::move(*this);
}
ParamSpec&& ParamSpec::with_shape(int rows, int cols) && {
  length = rows;
  row_length = cols;
  return std::move(*this);
}

ParamSpec&& ParamSpec::optional_key() && {
  optional = true;
  return std::move(*this);
}

namespace {

// Shortest text that reads back to the same double ("0.1", "60", "1e-05").
std::string number_text(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string bound_text(const ParamSpec& s) {
  if (s.min && s.max) {
    return std::string("in ") + (s.min_exclusive ? "(" : "[") + number_text(*s.min) + ", " +
           number_text(*s.max) + (s.max_exclusive ? ")" : "]");
  }
  if (s.min) return std::string(s.min_exclusive ? "> " : ">= ") + number_text(*s.min);
  if (s.max) return std::string(s.max_exclusive ? "< " : "<= ") + number_text(*s.max);
  return "";
}

bool in_bounds(const ParamSpec& s, double v) {
  if (s.min && (s.min_exclusive ? !(v > *s.min) : !(v >= *s.min))) return false;
  if (s.max && (s.max_exclusive ? !(v < *s.max) : !(v <= *s.max))) return false;
  return true;
}

}  // namespace

std::string ParamSpec::rule_text() const {
  std::string bounds = bound_text(*this);
  switch (type) {
    case ParamType::kNumber:
    case ParamType::kInteger:
      return bounds;
    case ParamType::kBool:
      return "";
    case ParamType::kString: {
      if (choices.empty()) return "non-empty";
      std::string out = "one of: ";
      for (size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + choices[i];
      return out;
    }
    case ParamType::kNumberList: {
      std::string out = length > 0 ? std::to_string(length) + " numbers" : "1 or more numbers";
      if (!bounds.empty()) out += ", each " + bounds;
      return out;
    }
    case ParamType::kNumberMatrix: {
      std::string out = (length > 0 ? std::to_string(length) : std::string("N")) + " rows of " +
                        (row_length > 0 ? std::to_string(row_length) : std::string("M")) + " numbers";
      if (!bounds.empty()) out += ", each " + bounds;
      return out;
    }
    case ParamType::kStringList:
      return max_length >= 0 ? "at most " + std::to_string(max_length) + " distinct names" : "distinct names";
  }
  return "";
}

std::optional<std::string> check_value(const ParamSpec& spec, const ParamValue& value) {
  const std::string rule = spec.rule_text();
  auto expected = [&](const std::string& got) {
    std::string what = std::string("expected a ") + to_string(spec.type);
    if (!rule.empty()) what += " (" + rule + ")";
    return what + ", got " + got;
  };
  auto check_number = [&](double v) -> bool { return std::isfinite(v) && in_bounds(spec, v); };

  switch (spec.type) {
    case ParamType::kNumber: {
      double v = std::get<double>(value);
      if (!check_number(v)) return expected(number_text(v));
      return std::nullopt;
    }
    case ParamType::kInteger: {
      auto v = std::get<std::int64_t>(value);
      if (!in_bounds(spec, static_cast<double>(v))) return expected(std::to_string(v));
      return std::nullopt;
    }
    case ParamType::kBool:
      return std::nullopt;
    case ParamType::kString: {
      const auto& v = std::get<std::string>(value);
      if (v.empty()) return expected("an empty string");
      if (spec.choices.empty()) return std::nullopt;
      for (const auto& c : spec.choices)
        if (c == v) return std::nullopt;
      return expected("'" + v + "'");
    }
    case ParamType::kNumberList: {
      const auto& v = std::get<NumberList>(value);
      if (v.empty() || (spec.length > 0 && static_cast<int>(v.size()) != spec.length))
        return expected(std::to_string(v.size()) + " numbers");
      for (double x : v)
        if (!check_number(x)) return expected(format_value(value));
      return std::nullopt;
    }
    case ParamType::kNumberMatrix: {
      const auto& m = std::get<NumberMatrix>(value);
      if (m.empty() || (spec.length > 0 && static_cast<int>(m.size()) != spec.length))
        return expected(std::to_string(m.size()) + " rows");
      const size_t cols = m.front().size();
      for (const auto& row : m) {
        if (row.empty() || row.size() != cols ||
            (spec.row_length > 0 && static_cast<int>(row.size()) != spec.row_length))
          return expected("a row of " + std::to_string(row.size()) + " numbers");
        for (double x : row)
          if (!check_number(x)) return expected(format_value(value));
      }
      return std::nullopt;
    }
    case ParamType::kStringList: {
      const auto& names = std::get<StringList>(value);
      if (spec.max_length >= 0 && static_cast<int>(names.size()) > spec.max_length)
        return expected(std::to_string(names.size()) + " names");
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i].empty()) return expected("an empty name");
        for (size_t j = 0; j < i; ++j)
          if (names[j] == names[i]) return expected("'" + names[i] + "' twice");
      }
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::string format_value(const ParamValue& value) {
  struct Visitor {
    std::string operator()(double v) const { return number_text(v); }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return v; }
    std::string operator()(const NumberList& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number_text(v[i]);
      return out + "]";
    }
    std::string operator()(const NumberMatrix& m) const {
      std::string out = "[";
      for (size_t i = 0; i < m.size(); ++i) out += (i ? ", " : "") + (*this)(m[i]);
      return out + "]";
    }
    std::string operator()(const StringList& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

const ParamValue& ParamSet::at(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::out_of_range("parameter '" + key + "' is not set");
  return it->second;
}
double ParamSet::number(const std::string& key) const { return std::get<double>(at(key)); }
std::int64_t ParamSet::integer(const std::string& key) const { return std::get<std::int64_t>(at(key)); }
bool ParamSet::boolean(const std::string& key) const { return std::get<bool>(at(key)); }
const std::string& ParamSet::string(const std::string& key) const { return std::get<std::string>(at(key)); }
const NumberList& ParamSet::number_list(const std::string& key) const {
  return std::get<NumberList>(at(key));
}
const NumberMatrix& ParamSet::number_matrix(const std::string& key) const {
  return std::get<NumberMatrix>(at(key));
}
const StringList& ParamSet::string_list(const std::string& key) const { return std::get<StringList>(at(key)); }

ParamSet defaults_of(const std::vector<ParamSpec>& specs) {
  ParamSet set;
  for (const auto& s : specs) {
    if (s.optional && !s.default_value) continue;
    if (!s.default_value) throw std::invalid_argument("parameter '" + s.key + "' has no default");
    set.set(s.key, *s.default_value);
  }
  return set;
}

}  // namespace trackbench
