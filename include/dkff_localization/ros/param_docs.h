// The documentation and defaults that the parameter schema produces (param_schema.h): the tables of
// docs/NODE.md and the defaults test_param_schema.py compares with config/default.yaml. Printed by
// dkff_param_schema (`make param-docs` writes them into docs/NODE.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace dkff_localization {

/// Markdown of the node's keys (key, type, unit, default, range, meaning) and of the per-input keys.
std::string parameterTablesMarkdown();
/// Markdown of the input types (type, message, what is fused).
std::string inputTypesMarkdown();

/// Every key outside `inputs` with its default as JSON ("motion.wheelbase", "2.7"); optional blocks
/// (gps_origin) and keys without a default are left out.
std::vector<std::pair<std::string, std::string>> defaultValuesJson();
/// Every per-input key as "<type>.<key>" with its default as JSON ("null" when required).
std::vector<std::pair<std::string, std::string>> inputDefaultValuesJson();

/// The generated sections of a document: name -> content, between the lines
/// "<!-- generated: NAME ... -->" and "<!-- end of generated: NAME -->".
std::vector<std::pair<std::string, std::string>> generatedSections();
/// `doc` with each generated section replaced; `missing` gets the names whose markers are absent.
std::string spliceGeneratedSections(const std::string& doc, std::vector<std::string>* missing);

}  // namespace dkff_localization
