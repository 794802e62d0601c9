#include "yaml_params.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <regex>
#include <stdexcept>

namespace dkff_localization {
namespace replay {

namespace {

// YAML 1.1 scalars as rosparam reads them: plain integers, floats, booleans; everything else is a string.
XmlRpc::XmlRpcValue scalar(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return XmlRpc::XmlRpcValue(s);  // quoted: always a string
  static const std::regex kInt("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?");
  if (std::regex_match(s, kInt)) {
    errno = 0;
    const long v = std::strtol(s.c_str(), nullptr, 10);
    if (errno == 0 && v >= INT32_MIN && v <= INT32_MAX) return XmlRpc::XmlRpcValue(static_cast<int>(v));
    return XmlRpc::XmlRpcValue(std::strtod(s.c_str(), nullptr));
  }
  if (std::regex_match(s, kFloat)) return XmlRpc::XmlRpcValue(std::strtod(s.c_str(), nullptr));
  if (s == ".inf" || s == "+.inf" || s == ".Inf") return XmlRpc::XmlRpcValue(HUGE_VAL);
  if (s == "-.inf" || s == "-.Inf") return XmlRpc::XmlRpcValue(-HUGE_VAL);
  if (s == "true" || s == "True" || s == "TRUE") return XmlRpc::XmlRpcValue(true);
  if (s == "false" || s == "False" || s == "FALSE") return XmlRpc::XmlRpcValue(false);
  return XmlRpc::XmlRpcValue(s);
}

XmlRpc::XmlRpcValue convert(const YAML::Node& node) {
  XmlRpc::XmlRpcValue out;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return scalar(node);
    case YAML::NodeType::Sequence: {
      out.setSize(static_cast<int>(node.size()));
      for (std::size_t i = 0; i < node.size(); ++i) out[static_cast<int>(i)] = convert(node[i]);
      return out;
    }
    case YAML::NodeType::Map: {
      out.begin();  // make it a (possibly empty) struct
      for (const auto& kv : node) {
        if (kv.second.IsNull()) continue;  // `key:` / `key: ~` sets nothing, as with rosparam
        out[kv.first.as<std::string>()] = convert(kv.second);
      }
      return out;
    }
    default:
      return out;  // null / undefined: an invalid value
  }
}

}  // namespace

XmlRpc::XmlRpcValue parseYaml(const std::string& text, const std::string& where) {
  try {
    return convert(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
}

XmlRpc::XmlRpcValue loadYamlFile(const std::string& path) {
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot read the file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (node.IsNull()) {
    XmlRpc::XmlRpcValue empty;
    empty.begin();
    return empty;
  }
  if (!node.IsMap()) throw std::runtime_error(path + ": the configuration must be a YAML mapping");
  return convert(node);
}

void mergeInto(XmlRpc::XmlRpcValue& base, const XmlRpc::XmlRpcValue& overlay) {
  if (base.getType() != XmlRpc::XmlRpcValue::TypeStruct ||
      overlay.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    base = overlay;
    return;
  }
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    if (base.hasMember(it->first)) {
      mergeInto(base[it->first], it->second);
    } else {
      base[it->first] = it->second;
    }
  }
}

void setPath(XmlRpc::XmlRpcValue& tree, const std::string& dotted_key, const XmlRpc::XmlRpcValue& value) {
  if (dotted_key.empty()) throw std::runtime_error("empty parameter name");
  if (tree.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    tree = XmlRpc::XmlRpcValue();
    tree.begin();
  }
  const std::size_t dot = dotted_key.find('.');
  if (dot == std::string::npos) {
    tree[dotted_key] = value;
    return;
  }
  setPath(tree[dotted_key.substr(0, dot)], dotted_key.substr(dot + 1), value);
}

}  // namespace replay
}  // namespace dkff_localization
