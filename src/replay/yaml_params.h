// The localizer's YAML configuration as the XmlRpc parameter tree that loadLocalizerParams() reads, so that
// the offline replay takes exactly the files the node takes (rosparam semantics: later files merge over
// earlier ones key by key, a list replaces the list before it).
#pragma once

#include <xmlrpcpp/XmlRpcValue.h>

#include <string>

namespace dkff_localization {
namespace replay {

/// Parses one YAML document (a mapping) into a struct value. Throws std::runtime_error naming the file.
XmlRpc::XmlRpcValue loadYamlFile(const std::string& path);

/// Parses YAML text (a scalar, list or mapping). Throws std::runtime_error on a syntax error.
XmlRpc::XmlRpcValue parseYaml(const std::string& text, const std::string& where);

/// Merges `overlay` into `base`: structs key by key (recursively), anything else replaces.
void mergeInto(XmlRpc::XmlRpcValue& base, const XmlRpc::XmlRpcValue& overlay);

/// Sets `value` at a dotted key path ("initialization.mode"), creating structs on the way.
void setPath(XmlRpc::XmlRpcValue& tree, const std::string& dotted_key, const XmlRpc::XmlRpcValue& value);

}  // namespace replay
}  // namespace dkff_localization
