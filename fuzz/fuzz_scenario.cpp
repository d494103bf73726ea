// libFuzzer target: scenario TOML text -> parse_scenario (read.cpp, check.cpp, input_text.cpp).
// A ScenarioError is the expected answer to bad text; any other exception, a crash, a sanitizer
// report, a hang or an allocation over libFuzzer's limits is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "myxo/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const myxo::Scenario s = myxo::parse_scenario(text, "fuzz.toml");
    (void)s;
  } catch (const myxo::ScenarioError&) {
  }
  return 0;
}
