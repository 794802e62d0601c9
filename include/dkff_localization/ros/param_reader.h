// Typed, validated access to a ROS parameter tree (an XmlRpc struct), fuse-style: every failure throws a
// ParameterError whose message names the full key, e.g. "~inputs[2].gate_probability: must be in [0, 1)".
#pragma once

#include <xmlrpcpp/XmlRpcValue.h>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dkff_localization {

class ParameterError : public std::runtime_error {
 public:
  ParameterError(const std::string& key, const std::string& problem)
      : std::runtime_error(key + ": " + problem), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// Reads one struct level of a parameter tree. Integers are accepted where doubles are expected (YAML `30`).
/// Remembers which keys were read, so that misspelled keys can be reported (unusedKeys()).
class ParamReader {
 public:
  /// @param[in] tree   a struct, or an invalid value (treated as an empty struct)
  /// @param[in] prefix the key path of `tree` used in messages, e.g. "~" or "~inputs[0]"
  ParamReader(const XmlRpc::XmlRpcValue& tree, const std::string& prefix);

  bool has(const std::string& key) const;
  /// Full key path as used in messages ("~inputs[0].topic").
  std::string path(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  double getDouble(const std::string& key, double default_value) const;
  double requireDouble(const std::string& key) const;
  int getInt(const std::string& key, int default_value) const;
  bool getBool(const std::string& key, bool default_value) const;
  std::string getString(const std::string& key, const std::string& default_value) const;
  std::string requireString(const std::string& key) const;
  std::vector<double> getDoubles(const std::string& key, const std::vector<double>& default_value) const;
  std::vector<std::string> getStrings(const std::string& key, const std::vector<std::string>& default_value) const;

  /// Range-checked variants: the value must satisfy the condition, else ParameterError.
  double getPositive(const std::string& key, double default_value) const;     ///< > 0, finite
  double getNonNegative(const std::string& key, double default_value) const;  ///< >= 0, finite
  double getInRange(const std::string& key, double default_value, double lo, double hi) const;  ///< [lo, hi]
  std::string getOneOf(const std::string& key, const std::string& default_value,
                       const std::vector<std::string>& allowed) const;

  /// A nested struct (absent -> empty).
  ParamReader child(const std::string& key) const;
  /// A list of structs (absent -> empty list); element i has prefix "key[i]".
  std::vector<ParamReader> childList(const std::string& key) const;

  /// Keys present in this struct that were never read (likely misspelled), as full paths.
  std::vector<std::string> unusedKeys() const;

 private:
  const XmlRpc::XmlRpcValue* find(const std::string& key) const;
  double toDouble(const std::string& key, const XmlRpc::XmlRpcValue& v) const;

  std::shared_ptr<const XmlRpc::XmlRpcValue> tree_;
  std::string prefix_;
  mutable std::set<std::string> read_;
};

}  // namespace dkff_localization
