// dkff_param_schema: prints what the parameter schema produces (param_docs.h): the tables of docs/NODE.md,
// or the defaults as `key<TAB>json` lines; --update / --check a document's generated sections.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "dkff_localization/ros/param_docs.h"

namespace {

const char* kUsage =
    "usage: dkff_param_schema [--markdown | --defaults | --input-defaults | --update FILE | --check FILE]\n"
    "  --markdown        the input-type and parameter tables of docs/NODE.md\n"
    "  --defaults        every key outside `inputs` with its default, as `key<TAB>json` lines\n"
    "  --input-defaults  every per-input key as `type.key<TAB>json` lines\n"
    "  --update FILE     rewrite FILE's generated sections (between `<!-- generated: NAME` and\n"
    "                    `<!-- end of generated: NAME -->`)\n"
    "  --check FILE      exit 1 when FILE's generated sections differ from the schema\n";

bool readFile(const std::string& path, std::string& text) {
  std::ifstream f(path);
  if (!f) return false;
  std::ostringstream s;
  s << f.rdbuf();
  text = s.str();
  return true;
}

int splice(const std::string& path, bool write) {
  std::string doc;
  if (!readFile(path, doc)) {
    std::cerr << "dkff_param_schema: cannot read " << path << "\n";
    return 2;
  }
  std::vector<std::string> missing;
  const std::string updated = dkff_localization::spliceGeneratedSections(doc, &missing);
  for (const auto& m : missing) std::cerr << "dkff_param_schema: " << path << " has no generated section '" << m << "'\n";
  if (!missing.empty()) return 1;
  if (!write) {
    if (updated == doc) return 0;
    std::cerr << "dkff_param_schema: " << path << " disagrees with the parameter schema; run `make param-docs`\n";
    return 1;
  }
  if (updated != doc) {
    std::ofstream f(path);
    f << updated;
    if (!f) return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "--markdown";
  if (mode == "--help" || mode == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (mode == "--markdown") {
    for (const auto& [name, content] : dkff_localization::generatedSections()) std::cout << content << "\n";
    return 0;
  }
  if (mode == "--defaults" || mode == "--input-defaults") {
    const auto values = mode == "--defaults" ? dkff_localization::defaultValuesJson()
                                             : dkff_localization::inputDefaultValuesJson();
    for (const auto& [key, json] : values) std::cout << key << "\t" << json << "\n";
    return 0;
  }
  if ((mode == "--update" || mode == "--check") && argc == 3) return splice(argv[2], mode == "--update");
  std::cerr << kUsage;
  return 2;
}
