// Markdown tables and defaults from the parameter schema (param_docs.h).
#include "dkff_localization/ros/param_docs.h"

#include <algorithm>

#include "dkff_localization/ros/input_registry.h"
#include "dkff_localization/ros/param_tables.h"

namespace dkff_localization {

namespace {

std::string code(const std::string& key) { return "`" + key + "`"; }

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

/// The rows of the node's private namespace, in the order of the documentation.
std::vector<ParamRow> nodeRows() {
  const LoadContext ctx;
  std::vector<ParamRow> rows = describe(topLevelParams(), LocalizerParams{}, ctx);
  auto add = [&rows](std::vector<ParamRow> more) { rows.insert(rows.end(), more.begin(), more.end()); };
  add(describe(robustnessParams(), RobustnessParams{}, ctx, "robustness."));
  add(describe(motionParams(), core::MotionParams{}, ctx, "motion."));
  add(describe(initializationParams(), InitializationParams{}, ctx, "initialization."));
  add(describe(mapParams(), MapParams{}, ctx, "map."));
  add(describe(gpsOriginParams(), GeodeticOrigin{}, ctx, "gps_origin."));
  add(structuralParamRows());
  return rows;
}

/// One documentation row of a per-input key: the spec and its default for each type that has it.
struct InputRow {
  ParamSpec spec;
  std::vector<std::pair<std::string, std::string>> defaults;  ///< (type, shown default)
};

/// "1 (3 for camera_lines)": the most common default, then the others with their types.
std::string mergedDefault(const InputRow& row) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;  // default -> types, in first-seen order
  for (const auto& [type, text] : row.defaults) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == text; });
    if (it == groups.end()) groups.push_back({text, {type}});
    else it->second.push_back(type);
  }
  std::size_t main = 0;
  for (std::size_t i = 1; i < groups.size(); ++i) {
    if (groups[i].second.size() > groups[main].second.size()) main = i;
  }
  std::string text = groups[main].first;
  std::vector<std::string> others;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    if (i != main) others.push_back(groups[i].first + " for " + joined(groups[i].second));
  }
  return others.empty() ? text : text + " (" + joined(others) + ")";
}

std::vector<InputRow> inputRows() {
  std::vector<InputRow> rows;
  std::vector<std::string> types = configurableInputTypeNames();
  ParamSpec name("name", "", "unique; the local filter's name");
  name.as(ParamType::kString).requiredKey();
  ParamSpec type("type", "", "the input type (Input types above)");
  type.as(ParamType::kString).requiredKey().oneOf(types);
  rows.push_back({name, {{"all", "required"}}});
  rows.push_back({type, {{"all", "required"}}});
  const LoadContext ctx;
  for (const auto& f : commonInputParams()) {
    InputRow row{f.spec, {}};
    for (const auto& info : inputTypes()) {
      if (!info.configurable) continue;
      row.defaults.push_back({info.name, shownDefault({f.spec, f.value(inputDefaults(info.type), ctx)})});
    }
    rows.push_back(row);
  }
  // A key that several types share with the same spec is one row listing them.
  auto same = [](const ParamSpec& a, const ParamSpec& b) {
    return a.key == b.key && a.meaning == b.meaning && a.unit == b.unit && a.rangeText() == b.rangeText();
  };
  const std::size_t common = rows.size();
  for (const auto& info : inputTypes()) {
    if (!info.configurable) continue;
    const InputParams defaults = inputDefaults(info.type);
    for (const auto& f : info.keys) {
      const std::string shown = shownDefault({f.spec, f.value(defaults, ctx)});
      auto it = std::find_if(rows.begin() + common, rows.end(), [&](const InputRow& r) { return same(r.spec, f.spec); });
      if (it == rows.end()) rows.push_back({f.spec, {{info.name, shown}}});
      else it->defaults.push_back({info.name, shown});
    }
  }
  return rows;
}

std::string typesOf(const InputRow& row, std::size_t num_types) {
  if (row.defaults.size() == num_types || row.defaults.front().first == "all") return "all";
  std::vector<std::string> names;
  for (const auto& d : row.defaults) names.push_back(d.first);
  return joined(names);
}

}  // namespace

std::string parameterTablesMarkdown() {
  std::string out = "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& row : nodeRows()) {
    out += "| " + code(row.spec.key) + " | " + typeLetter(row.spec.type) + " | " + row.spec.unit + " | " +
           shownDefault(row) + " | " + row.spec.rangeText() + " | " + row.spec.meaning + " |\n";
  }
  out += "\nPer input (`inputs[i].<key>`):\n\n";
  out += "| key | type | unit | default | range | inputs | meaning |\n|---|---|---|---|---|---|---|\n";
  const std::size_t num_types = configurableInputTypeNames().size();
  for (const auto& row : inputRows()) {
    out += "| " + code(row.spec.key) + " | " + typeLetter(row.spec.type) + " | " + row.spec.unit + " | " +
           mergedDefault(row) + " | " + row.spec.rangeText() + " | " + typesOf(row, num_types) + " | " +
           row.spec.meaning + " |\n";
  }
  return out;
}

std::string inputTypesMarkdown() {
  std::string out = "| type | message | what is fused |\n|---|---|---|\n";
  for (const auto& info : inputTypes()) {
    if (info.configurable) out += "| " + code(info.name) + " | " + info.message + " | " + info.fused + " |\n";
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> defaultValuesJson() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& row : nodeRows()) {
    const bool optional_block = row.spec.key.rfind("gps_origin.", 0) == 0;
    if (optional_block || row.spec.required || row.spec.type == ParamType::kMap || row.spec.type == ParamType::kList) {
      continue;
    }
    out.push_back({row.spec.key, jsonText(row.value)});
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> inputDefaultValuesJson() {
  std::vector<std::pair<std::string, std::string>> out;
  const LoadContext ctx;
  for (const auto& info : inputTypes()) {
    if (!info.configurable) continue;
    const InputParams defaults = inputDefaults(info.type);
    for (const auto* table : {&commonInputParams(), &info.keys}) {
      for (const auto& f : *table) {
        out.push_back({info.name + "." + f.spec.key, f.spec.required ? "null" : jsonText(f.value(defaults, ctx))});
      }
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> generatedSections() {
  return {{"input types", inputTypesMarkdown()}, {"parameters", parameterTablesMarkdown()}};
}

std::string spliceGeneratedSections(const std::string& doc, std::vector<std::string>* missing) {
  std::string out = doc;
  for (const auto& [name, content] : generatedSections()) {
    const std::string begin = "<!-- generated: " + name, end = "<!-- end of generated: " + name + " -->";
    const auto b = out.find(begin);
    const auto e = out.find(end);
    if (b == std::string::npos || e == std::string::npos || e < b) {
      if (missing) missing->push_back(name);
      continue;
    }
    const auto body = out.find('\n', b) + 1;  // after the opening marker's line
    out = out.substr(0, body) + "\n" + content + "\n" + out.substr(e);
  }
  return out;
}

}  // namespace dkff_localization
