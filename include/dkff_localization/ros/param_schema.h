// The parameter schema: one table per parameter struct, one entry per key (key, type, unit, allowed range,
// meaning, and an accessor to the struct field). The loader reads and validates every key through its entry
// (errors name the key, the unit and the allowed range), the default is the field's initializer read through
// the same accessor (one literal per default), and `dkff_param_schema` prints the tables of docs/NODE.md and
// the defaults that test/python/test_param_schema.py compares with config/default.yaml.
// Rules between keys (refresh_distance < region_radius, ...) stay in the loaders after the table is read.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "dkff_localization/ros/param_reader.h"

namespace dkff_localization {

enum class ParamType { kBool, kInt, kDouble, kString, kStrings, kDoubles, kMap, kList };

/// What one key is: built with the chained setters, e.g. ParamSpec("frequency", "Hz", "output rate").in(0.1, 1000).
struct ParamSpec {
  ParamSpec(std::string key_, std::string unit_, std::string meaning_)
      : key(std::move(key_)), unit(std::move(unit_)), meaning(std::move(meaning_)) {}

  std::string key;
  std::string unit;     ///< "" for unitless
  std::string meaning;  ///< one sentence for the documentation table
  ParamType type = ParamType::kDouble;  ///< set from the field's C++ type by field()
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::vector<std::string> allowed;  ///< strings: the allowed values (empty = any)
  bool required = false;             ///< no default: the key must be given (strings: and not empty)
  bool default_3d = false;           ///< bools: the default is "the model is 3d"
  std::string shown_default;         ///< documentation: replaces the default's text (e.g. "unset")
  std::string shown_range;           ///< replaces the range's text ("[-2 pi, 2 pi]")

  ParamSpec& in(double lo_, double hi_) { return bounds(lo_, hi_, false, false); }  ///< [lo, hi]
  ParamSpec& positive() { return bounds(0.0, hi, true, false); }                     ///< > 0
  ParamSpec& nonNegative() { return bounds(0.0, hi, false, false); }                 ///< >= 0
  ParamSpec& atLeast(double lo_) { return bounds(lo_, hi, false, false); }           ///< >= lo
  ParamSpec& probability() { return bounds(0.0, 1.0, false, true); }                 ///< [0, 1)
  ParamSpec& openBelow(double lo_, double hi_) { return bounds(lo_, hi_, true, false); }  ///< (lo, hi]
  ParamSpec& oneOf(std::vector<std::string> values) { allowed = std::move(values); return *this; }
  ParamSpec& requiredKey() { required = true; return *this; }
  ParamSpec& defaultIs3d() { default_3d = true; return *this; }
  ParamSpec& shownAs(std::string text) { shown_default = std::move(text); return *this; }
  ParamSpec& rangeShownAs(std::string text) { shown_range = std::move(text); return *this; }
  ParamSpec& as(ParamType t) { type = t; return *this; }

  /// The allowed values as text: "[0.1, 1000]", "> 0", "[0, 1)", "{2d, 3d}", "" (anything).
  std::string rangeText() const;
  /// " [Hz]" or "".
  std::string unitSuffix() const { return unit.empty() ? std::string() : " [" + unit + "]"; }

 private:
  ParamSpec& bounds(double lo_, double hi_, bool lo_open_, bool hi_open_) {
    lo = lo_, hi = hi_, lo_open = lo_open_, hi_open = hi_open_;
    return *this;
  }
};

/// Whatever the defaults depend on besides the struct's initializers.
struct LoadContext {
  bool model_3d = true;
};

/// Reads `spec.key` from `r` (absent -> `current`), checks type and range; ParameterError names key, unit, range.
bool readParam(const ParamReader& r, const ParamSpec& spec, bool current);
int readParam(const ParamReader& r, const ParamSpec& spec, int current);
double readParam(const ParamReader& r, const ParamSpec& spec, double current);
std::string readParam(const ParamReader& r, const ParamSpec& spec, const std::string& current);
std::vector<std::string> readParam(const ParamReader& r, const ParamSpec& spec,
                                   const std::vector<std::string>& current);
std::vector<double> readParam(const ParamReader& r, const ParamSpec& spec, const std::vector<double>& current);

/// A default value of any parameter type.
using ParamValue = std::variant<bool, int, double, std::string, std::vector<std::string>, std::vector<double>>;
/// As the documentation shows it: 1e-10, 30, `""`, [a, b].
std::string docText(const ParamValue& v);
/// As JSON, exact (doubles with 17 digits): what test_param_schema.py compares with config/default.yaml.
std::string jsonText(const ParamValue& v);

template <class T>
constexpr ParamType paramTypeOf() {
  if constexpr (std::is_same_v<T, bool>) return ParamType::kBool;
  if constexpr (std::is_same_v<T, int>) return ParamType::kInt;
  if constexpr (std::is_same_v<T, double>) return ParamType::kDouble;
  if constexpr (std::is_same_v<T, std::string>) return ParamType::kString;
  if constexpr (std::is_same_v<T, std::vector<std::string>>) return ParamType::kStrings;
  if constexpr (std::is_same_v<T, std::vector<double>>) return ParamType::kDoubles;
}

/// One key of the struct S: its spec, how it is read into S, and S's value as YAML (for the defaults).
template <class S>
struct ParamField {
  ParamSpec spec;
  std::function<void(const ParamReader&, const LoadContext&, S&)> read;
  std::function<ParamValue(const S&, const LoadContext&)> value;
};

/// The field of S that `ref` (a generic lambda `[](auto& s) -> auto& { return s.x; }`) names.
template <class S, class Ref>
ParamField<S> field(ParamSpec spec, Ref ref) {
  using T = std::decay_t<decltype(ref(std::declval<S&>()))>;
  spec.type = paramTypeOf<T>();
  ParamField<S> f{spec, nullptr, nullptr};
  f.read = [ref, spec](const ParamReader& r, const LoadContext& ctx, S& s) {
    T& v = ref(s);
    if constexpr (std::is_same_v<T, bool>) {
      if (spec.default_3d) v = ctx.model_3d;
    }
    v = readParam(r, spec, v);
  };
  f.value = [ref, spec](const S& s, const LoadContext& ctx) -> ParamValue {
    if constexpr (std::is_same_v<T, bool>) {
      if (spec.default_3d) return ctx.model_3d;
    }
    return ref(s);
  };
  return f;
}

template <class S>
using ParamTable = std::vector<ParamField<S>>;

template <class S>
void readFields(const ParamTable<S>& table, const ParamReader& r, const LoadContext& ctx, S& s) {
  for (const auto& f : table) f.read(r, ctx, s);
}

/// One row of a documentation table: the spec and its default as shown.
struct ParamRow {
  ParamSpec spec;
  ParamValue value;
};

/// The rows of `table` with the defaults of `defaults` (a default-constructed S, or one preset by input type).
template <class S>
std::vector<ParamRow> describe(const ParamTable<S>& table, const S& defaults, const LoadContext& ctx,
                               const std::string& prefix = "") {
  std::vector<ParamRow> rows;
  for (const auto& f : table) {
    ParamRow row{f.spec, f.value(defaults, ctx)};
    row.spec.key = prefix + row.spec.key;
    rows.push_back(std::move(row));
  }
  return rows;
}

/// The type letter of the documentation tables: d, i, b, s, l of s, l of d, map, l.
std::string typeLetter(ParamType t);
/// The default as the documentation shows it: "required", "true in 3d", shown_default, or docText.
std::string shownDefault(const ParamRow& row);

}  // namespace dkff_localization
