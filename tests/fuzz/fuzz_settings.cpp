// libFuzzer harness: the settings files (YAML through core's settings table) of storey map,
// storey extract and storey simulate. The first byte picks the table, the rest is the file.
#include <cstdint>

#include "fuzz_file.hpp"
#include "storey/semantics/options.hpp"
#include "storey/sim/config.hpp"
#include "storey/slam/options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path file = storey::fuzz::fuzz_file("settings.yaml", data + 1, size - 1);
  storey::DiagnosticList diagnostics;
  switch (data[0] % 3) {
    case 0: {
      storey::slam::MappingOptions options;
      storey::slam::read_mapping_options(file, &options, diagnostics);
      break;
    }
    case 1: {
      storey::semantics::ExtractionOptions options;
      storey::semantics::read_extraction_options(file, &options, diagnostics);
      break;
    }
    default: {
      storey::sim::SimOptions options;
      storey::sim::read_sim_options(file, &options, diagnostics);
      break;
    }
  }
  return 0;
}
