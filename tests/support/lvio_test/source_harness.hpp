#pragma once
// Runs a Source outside the scheduler: a SourceContext whose channels keep their role names and whose warnings
// are kept for the test to inspect.
#include <memory>
#include <string>
#include <vector>

#include "lvio/host/config.hpp"
#include "lvio/source.hpp"

namespace lvio::test {

class SourceHarness final : public SourceContext {
 public:
  explicit SourceHarness(std::string name = "source") : name_(std::move(name)), diag_(name_, timings_, warnings_) {}
  const std::string& instance_name() const override { return name_; }
  std::string channel(const std::string& role) const override { return role; }
  Diagnostics& diagnostics() override { return diag_; }
  const WarningLog& warnings() const { return warnings_; }

  // Validates `yaml` against the source's spec, as the System would, then configures it.
  void configure(Source& source, const PluginSpec& spec, const std::string& yaml = "{}") {
    const ConfigNode node = parse_config_text(yaml, "test.yaml");
    source.configure(*this, resolve_params(&node, spec.params, "sources." + name_, {"source", "channels"}));
  }

  static std::vector<MeasurementPtr> drain(Source& source) {
    std::vector<MeasurementPtr> out;
    while (auto m = source.next()) out.push_back(std::move(m));
    return out;
  }

 private:
  std::string name_;
  TimingTable timings_;
  WarningLog warnings_;
  Diagnostics diag_;
};

}  // namespace lvio::test
