// dkff_replay: replays a bag through the localizer offline, as fast as the CPU allows (no roscore).
//
//   dkff_replay [--config FILE]... [--set KEY=YAML]... [--map-bag BAG] [--output OUT.bag] [--csv EST.csv]
//               [--status-csv STATUS.csv] [--summary SUMMARY.json] [--time-core] INPUT.bag
//
// Configs load like the node's rosparam files (config/default.yaml first, then a sensor set over it); --set
// overrides one key afterwards (dotted path, YAML value: --set model=2d, --set initialization.mode=pose).
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bag_replay.h"
#include "dkff_localization/ros/parameters.h"
#include "yaml_params.h"

namespace {

using dkff_localization::replay::ReplayOptions;

const char* kUsage =
    "usage: dkff_replay [--config FILE]... [--set KEY=YAML]... [--map-bag BAG] [--output OUT.bag]\n"
    "                   [--csv ESTIMATE.csv] [--status-csv STATUS.csv] [--summary SUMMARY.json]\n"
    "                   [--copy TOPIC,...] [--node-name NAME] [--time-core] INPUT.bag\n"
    "  --config FILE   localizer parameters (YAML, as loaded into the node's namespace); repeatable, later\n"
    "                  files merge over earlier ones (list values such as `inputs` are replaced)\n"
    "  --set KEY=YAML  override one parameter after the files (dotted key), e.g. --set model=2d\n"
    "  --map-bag BAG   read the HdMap from BAG instead of the input bag's `map` topic\n"
    "  --output BAG    write odometry/filtered, <node-name>/local_filters and the --copy topics\n"
    "  --csv FILE      estimate as CSV (stamp_s, x_m, y_m, z_m, yaw_rad, cov_00..cov_55)\n"
    "  --status-csv F  local filter statuses once per second of bag time\n"
    "  --summary FILE  timing and counts as JSON (with the CPU inside the localizer, as --time-core)\n"
    "  --time-core     measure the thread CPU inside the localizer (two system calls per message)\n"
    "  --copy TOPICS   comma-separated topics copied to --output (default ground_truth/odom,gps/fix,map)\n";

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "dkff_replay: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace dkff_localization;
  XmlRpc::XmlRpcValue tree;
  tree.begin();
  ReplayOptions options;
  std::string summary_path;
  std::vector<std::string> positional;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a == "--config") {
        replay::mergeInto(tree, replay::loadYamlFile(value()));
      } else if (a == "--set") {
        const std::string kv = value();
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw std::runtime_error("--set needs KEY=VALUE, got '" + kv + "'");
        replay::setPath(tree, kv.substr(0, eq), replay::parseYaml(kv.substr(eq + 1), "--set " + kv));
      } else if (a == "--map-bag") {
        options.map_bag = value();
      } else if (a == "--output") {
        options.output_bag = value();
      } else if (a == "--csv") {
        options.estimate_csv = value();
      } else if (a == "--status-csv") {
        options.status_csv = value();
      } else if (a == "--summary") {
        summary_path = value();
        options.time_core = true;
      } else if (a == "--time-core") {
        options.time_core = true;
      } else if (a == "--copy") {
        options.copy_topics = splitComma(value());
      } else if (a == "--node-name") {
        options.node_name = value();
      } else if (!a.empty() && a[0] == '-') {
        throw std::runtime_error("unknown option " + a + "\n" + kUsage);
      } else {
        positional.push_back(a);
      }
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (positional.size() != 1) return fail(std::string("exactly one input bag expected\n") + kUsage);
  options.input_bag = positional[0];

  LocalizerParams params;
  try {
    std::vector<std::string> unused;
    params = loadLocalizerParams(tree, &unused);
    for (const auto& key : unused)
      std::fprintf(stderr, "dkff_replay: unknown parameter %s ignored (misspelled?)\n", key.c_str());
  } catch (const std::exception& e) {
    return fail(std::string("bad parameters: ") + e.what());
  }

  replay::ReplayResult r;
  try {
    replay::BagReplay replay(params, options);
    r = replay.run();
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const double factor = r.wall_s > 0.0 ? r.bag_duration_s / r.wall_s : 0.0;
  char core[64] = "";
  if (options.time_core) std::snprintf(core, sizeof(core), ", %.3f s CPU in the localizer", r.core_s);
  std::printf("dkff_replay: %.1f s of bag in %.3f s wall (%.0fx real time)%s; %zu input messages, %zu estimates, "
              "%llu fusion epochs (%llu rewinds)%s\n",
              r.bag_duration_s, r.wall_s, factor, core, r.messages, r.estimates,
              static_cast<unsigned long long>(r.epochs), static_cast<unsigned long long>(r.refilters),
              r.had_map ? "" : " (no HdMap: map inputs unused)");
  if (!summary_path.empty()) {
    std::ofstream f(summary_path);
    f << "{\"bag_duration_s\": " << r.bag_duration_s << ", \"wall_s\": " << r.wall_s
      << ", \"core_cpu_s\": " << r.core_s << ", \"real_time_factor\": " << factor
      << ", \"messages\": " << r.messages << ", \"estimates\": " << r.estimates << ", \"epochs\": " << r.epochs
      << ", \"refilters\": " << r.refilters
      << ", \"had_map\": " << (r.had_map ? "true" : "false") << "}\n";
    if (!f) return fail(summary_path + ": cannot write");
  }
  return r.estimates > 0 ? 0 : 1;
}
