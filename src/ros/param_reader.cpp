#include "dkff_localization/ros/param_reader.h"

#include <cmath>
#include <sstream>

namespace dkff_localization {

using XmlRpc::XmlRpcValue;

namespace {

std::string typeName(const XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpcValue::TypeBoolean:
      return "a boolean";
    case XmlRpcValue::TypeInt:
      return "an integer";
    case XmlRpcValue::TypeDouble:
      return "a number";
    case XmlRpcValue::TypeString:
      return "a string";
    case XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpcValue::TypeStruct:
      return "a map";
    default:
      return "an unsupported value";
  }
}

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

ParamReader::ParamReader(const XmlRpcValue& tree, const std::string& prefix)
    : tree_(std::make_shared<const XmlRpcValue>(tree)), prefix_(prefix) {
  if (tree.valid() && tree.getType() != XmlRpcValue::TypeStruct) {
    throw ParameterError(prefix_.empty() ? "~" : prefix_, "must be a map of keys, got " + typeName(tree));
  }
}

std::string ParamReader::path(const std::string& key) const {
  if (prefix_.empty() || prefix_ == "~") return "~" + key;
  return prefix_ + "." + key;
}

void ParamReader::fail(const std::string& key, const std::string& problem) const {
  throw ParameterError(path(key), problem);
}

const XmlRpcValue* ParamReader::find(const std::string& key) const {
  read_.insert(key);
  if (!tree_->valid() || !tree_->hasMember(key)) return nullptr;
  return &(*tree_)[key];
}

bool ParamReader::has(const std::string& key) const { return tree_->valid() && tree_->hasMember(key); }

double ParamReader::toDouble(const std::string& key, const XmlRpcValue& v) const {
  XmlRpcValue copy = v;  // XmlRpcValue's conversions are non-const
  if (v.getType() == XmlRpcValue::TypeDouble) return static_cast<double>(copy);
  if (v.getType() == XmlRpcValue::TypeInt) return static_cast<int>(copy);
  fail(key, "must be a number, got " + typeName(v));
}

double ParamReader::getDouble(const std::string& key, double default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  const double d = toDouble(key, *v);
  if (!std::isfinite(d)) fail(key, "must be finite");
  return d;
}

double ParamReader::requireDouble(const std::string& key) const {
  if (!find(key)) fail(key, "required number is missing");
  return getDouble(key, 0.0);
}

int ParamReader::getInt(const std::string& key, int default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  if (v->getType() != XmlRpcValue::TypeInt) fail(key, "must be an integer, got " + typeName(*v));
  XmlRpcValue copy = *v;
  return static_cast<int>(copy);
}

bool ParamReader::getBool(const std::string& key, bool default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  if (v->getType() != XmlRpcValue::TypeBoolean) fail(key, "must be true or false, got " + typeName(*v));
  XmlRpcValue copy = *v;
  return static_cast<bool>(copy);
}

std::string ParamReader::getString(const std::string& key, const std::string& default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  if (v->getType() != XmlRpcValue::TypeString) fail(key, "must be a string, got " + typeName(*v));
  XmlRpcValue copy = *v;
  return static_cast<std::string>(copy);
}

std::string ParamReader::requireString(const std::string& key) const {
  if (!find(key)) fail(key, "required string is missing");
  const std::string s = getString(key, "");
  if (s.empty()) fail(key, "must not be empty");
  return s;
}

std::vector<double> ParamReader::getDoubles(const std::string& key,
                                            const std::vector<double>& default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  if (v->getType() != XmlRpcValue::TypeArray) fail(key, "must be a list of numbers, got " + typeName(*v));
  std::vector<double> out;
  for (int i = 0; i < v->size(); ++i) {
    const double d = toDouble(key, (*v)[i]);
    if (!std::isfinite(d)) fail(key, "element " + std::to_string(i) + " must be finite");
    out.push_back(d);
  }
  return out;
}

std::vector<std::string> ParamReader::getStrings(const std::string& key,
                                                 const std::vector<std::string>& default_value) const {
  const XmlRpcValue* v = find(key);
  if (!v) return default_value;
  if (v->getType() != XmlRpcValue::TypeArray) fail(key, "must be a list of strings, got " + typeName(*v));
  std::vector<std::string> out;
  for (int i = 0; i < v->size(); ++i) {
    if ((*v)[i].getType() != XmlRpcValue::TypeString) {
      fail(key, "element " + std::to_string(i) + " must be a string, got " + typeName((*v)[i]));
    }
    XmlRpcValue copy = (*v)[i];
    out.push_back(static_cast<std::string>(copy));
  }
  return out;
}

double ParamReader::getPositive(const std::string& key, double default_value) const {
  const double d = getDouble(key, default_value);
  if (!(d > 0.0)) fail(key, "must be > 0, got " + str(d));
  return d;
}

double ParamReader::getNonNegative(const std::string& key, double default_value) const {
  const double d = getDouble(key, default_value);
  if (!(d >= 0.0)) fail(key, "must be >= 0, got " + str(d));
  return d;
}

double ParamReader::getInRange(const std::string& key, double default_value, double lo, double hi) const {
  const double d = getDouble(key, default_value);
  if (!(d >= lo && d <= hi)) fail(key, "must be in [" + str(lo) + ", " + str(hi) + "], got " + str(d));
  return d;
}

std::string ParamReader::getOneOf(const std::string& key, const std::string& default_value,
                                  const std::vector<std::string>& allowed) const {
  const std::string s = getString(key, default_value);
  for (const auto& a : allowed) {
    if (s == a) return s;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "must be one of {" + list + "}, got '" + s + "'");
}

ParamReader ParamReader::child(const std::string& key) const {
  const XmlRpcValue* v = find(key);
  if (!v) return ParamReader(XmlRpcValue(), path(key));
  if (v->getType() != XmlRpcValue::TypeStruct) fail(key, "must be a map of keys, got " + typeName(*v));
  return ParamReader(*v, path(key));
}

std::vector<ParamReader> ParamReader::childList(const std::string& key) const {
  const XmlRpcValue* v = find(key);
  std::vector<ParamReader> out;
  if (!v) return out;
  if (v->getType() != XmlRpcValue::TypeArray) fail(key, "must be a list, got " + typeName(*v));
  for (int i = 0; i < v->size(); ++i) {
    const std::string element = path(key) + "[" + std::to_string(i) + "]";
    if ((*v)[i].getType() != XmlRpcValue::TypeStruct) {
      throw ParameterError(element, "must be a map of keys, got " + typeName((*v)[i]));
    }
    out.emplace_back((*v)[i], element);
  }
  return out;
}

std::vector<std::string> ParamReader::unusedKeys() const {
  std::vector<std::string> out;
  if (!tree_->valid()) return out;
  for (auto it = tree_->begin(); it != tree_->end(); ++it) {
    if (!read_.count(it->first)) out.push_back(path(it->first));
  }
  return out;
}

}  // namespace dkff_localization
