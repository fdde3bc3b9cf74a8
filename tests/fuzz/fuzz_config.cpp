// The YAML config loader: the input is main.yaml, inc.yaml (which main.yaml may include, or itself include) and
// one --set assignment per line, cut by "@@@@" lines. The composed tree is then checked against the host's own
// sections (scheduler, graph, output, graph.families), as fusion_host does before it loads any plugin.
#include <sstream>

#include "fuzz_support.hpp"
#include "lvio/host/config.hpp"
#include "lvio/host/system.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = lvio::fuzz::split_input(data, size, 3);
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string main_path = dir.write("main.yaml", parts[0]);
  dir.write("inc.yaml", parts[1]);
  // An error may name any file of the input: an include names one more.
  LVIO_FUZZ_EXPECT_NAMED((std::vector<std::string>{dir.path(), "--set"}), {
    lvio::ConfigNode root = lvio::load_config_file(main_path);
    std::istringstream sets(parts[2]);
    for (std::string line; std::getline(sets, line);) lvio::apply_override(root, line);
    lvio::resolve_params(root.find("scheduler"), lvio::System::scheduler_specs(), "scheduler");
    const lvio::ConfigNode* graph = root.find("graph");
    lvio::resolve_params(graph, lvio::System::graph_specs(), "graph", {"families"});
    lvio::resolve_params(root.find("output"), lvio::System::output_specs(), "output");
    if (graph && graph->is_map())
      if (const lvio::ConfigNode* families = graph->find("families"); families && families->is_map())
        for (const auto& [name, node] : families->entries)
          lvio::resolve_params(&node, lvio::System::family_specs(), "graph.families." + name);
    lvio::fnv1a_hex(lvio::canonical_text(root));
  });
  return 0;
}
