// Reading one key through its ParamSpec, and the text of specs and values (param_schema.h).
#include "dkff_localization/ros/param_schema.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace dkff_localization {

namespace {

/// The shortest text that reads back as the same double, with a short exponent (1e-10, 1e6).
std::string shortNumber(double v) {
  char buf[32];
  if (v == std::floor(v) && std::abs(v) < 1e6) {  // whole numbers as such (30, not 3e1)
    std::snprintf(buf, sizeof(buf), "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
  const bool negative = exponent[0] == '-';
  exponent = exponent.substr(exponent[0] == '-' || exponent[0] == '+' ? 1 : 0);
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + (negative ? "-" : "") + exponent;
}

std::string withUnit(const std::string& text, const ParamSpec& spec) {
  return spec.unit.empty() ? text : text + " " + spec.unit;
}

/// "in [0.1, 1000] Hz" / "> 0 m" / "one of {a, b}".
std::string allowedText(const ParamSpec& spec) {
  const std::string r = spec.rangeText();
  if (!spec.allowed.empty()) return "one of " + r;
  const bool interval = std::isfinite(spec.lo) && std::isfinite(spec.hi);
  return withUnit((interval ? "in " : "") + r, spec);
}

bool inRange(const ParamSpec& spec, double v) {
  if (spec.lo_open ? !(v > spec.lo) : !(v >= spec.lo)) return false;
  if (spec.hi_open ? !(v < spec.hi) : !(v <= spec.hi)) return false;
  return true;
}

/// "[a, b]" with each element as `text` writes it.
template <class T, class F>
std::string listText(const std::vector<T>& values, F text) {
  std::string s;
  for (const auto& v : values) s += (s.empty() ? "" : ", ") + text(v);
  return "[" + s + "]";
}

bool bounded(const ParamSpec& spec) { return std::isfinite(spec.lo) || std::isfinite(spec.hi); }

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string ParamSpec::rangeText() const {
  if (!shown_range.empty()) return shown_range;
  if (!allowed.empty()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    return "{" + list + "}";
  }
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string(lo_open ? "(" : "[") + shortNumber(lo) + ", " + shortNumber(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + shortNumber(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + shortNumber(hi);
  return "";
}

bool readParam(const ParamReader& r, const ParamSpec& spec, bool current) {
  return r.getBool(spec.key, current);
}

int readParam(const ParamReader& r, const ParamSpec& spec, int current) {
  const int v = r.getInt(spec.key, current);
  if (bounded(spec) && !inRange(spec, v)) {
    r.fail(spec.key, "must be " + allowedText(spec) + ", got " + withUnit(std::to_string(v), spec));
  }
  return v;
}

double readParam(const ParamReader& r, const ParamSpec& spec, double current) {
  if (spec.required && !r.has(spec.key)) r.fail(spec.key, "required number is missing");
  const double v = r.getDouble(spec.key, current);
  if (bounded(spec) && !inRange(spec, v)) {
    r.fail(spec.key, "must be " + allowedText(spec) + ", got " + withUnit(shortNumber(v), spec));
  }
  return v;
}

std::string readParam(const ParamReader& r, const ParamSpec& spec, const std::string& current) {
  if (spec.required) return r.requireString(spec.key);
  if (spec.allowed.empty()) return r.getString(spec.key, current);
  return r.getOneOf(spec.key, current, spec.allowed);
}

std::vector<std::string> readParam(const ParamReader& r, const ParamSpec& spec,
                                   const std::vector<std::string>& current) {
  return r.getStrings(spec.key, current);
}

std::vector<double> readParam(const ParamReader& r, const ParamSpec& spec, const std::vector<double>& current) {
  return r.getDoubles(spec.key, current);
}

std::string docText(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(int v) const { return std::to_string(v); }
    std::string operator()(double v) const { return shortNumber(v); }
    std::string operator()(const std::string& v) const { return v.empty() ? "`\"\"`" : "`" + v + "`"; }
    std::string operator()(const std::vector<std::string>& v) const {
      return listText(v, [](const std::string& e) { return e; });
    }
    std::string operator()(const std::vector<double>& v) const { return listText(v, shortNumber); }
  };
  return std::visit(Visitor{}, value);
}

std::string jsonText(const ParamValue& value) {
  struct Visitor {
    static std::string number(double v) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.17g", v);
      return buf;
    }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(int v) const { return std::to_string(v); }
    std::string operator()(double v) const { return number(v); }
    std::string operator()(const std::string& v) const { return jsonString(v); }
    std::string operator()(const std::vector<std::string>& v) const { return listText(v, jsonString); }
    std::string operator()(const std::vector<double>& v) const { return listText(v, number); }
  };
  return std::visit(Visitor{}, value);
}

std::string typeLetter(ParamType t) {
  switch (t) {
    case ParamType::kBool:
      return "b";
    case ParamType::kInt:
      return "i";
    case ParamType::kDouble:
      return "d";
    case ParamType::kString:
      return "s";
    case ParamType::kStrings:
      return "l of s";
    case ParamType::kDoubles:
      return "l of d";
    case ParamType::kMap:
      return "map";
    case ParamType::kList:
      return "l";
  }
  return "?";
}

std::string shownDefault(const ParamRow& row) {
  if (!row.spec.shown_default.empty()) return row.spec.shown_default;
  if (row.spec.required) return "required";
  if (row.spec.default_3d) return "true in 3d";
  return docText(row.value);
}

}  // namespace dkff_localization
