// Fuzz target: the strict YAML loader through the run-time configs' readers (leg,
// firmware, executive). Every input is either read or refused with a ConfigError;
// anything else (a crash, another exception, a sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/model/leg_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    springbok::model::parse_leg_config(text, "fuzz.yaml");
  } catch (const springbok::model::ConfigError&) {
  }
  try {
    springbok::firmware_app::parse_firmware_config(text, "fuzz.yaml");
  } catch (const springbok::model::ConfigError&) {
  }
  try {
    springbok::fsm::parse_executive_config(text, "fuzz.yaml");
  } catch (const springbok::model::ConfigError&) {
  }
  return 0;
}
