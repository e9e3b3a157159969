// libFuzzer harness: scanner, parser and formatter on arbitrary bytes. Formatting must be
// idempotent whenever the input parses.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "parser.hpp"
#include "storey/script/format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source(reinterpret_cast<const char*>(data), size);
  storey::DiagnosticList diagnostics;
  storey::script::detail::parse(source, "fuzz.scene", diagnostics);
  storey::DiagnosticList d1, d2;
  const auto once = storey::script::format_script(source, "fuzz.scene", d1);
  if (once) {
    const auto twice = storey::script::format_script(*once, "fuzz.scene", d2);
    if (!twice || *twice != *once) std::abort();  // fmt must be idempotent
  }
  return 0;
}
