// The Intel log and its reference relations (../shared/data), as the SLAM benchmarks read them.
#pragma once

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/slam/evaluation.hpp"

namespace storey::bench {

struct IntelLog {
  Dataset log;
  std::vector<slam::Relation> relations;
};

// The log and relations; nullopt with *status set when the benchmark should stop: 0 when the
// data is absent (nothing to measure, said on stdout), 1 when it cannot be read.
inline std::optional<IntelLog> read_intel_log(const char* bench, int* status) {
  const std::filesystem::path data =
      std::filesystem::path(STOREY_SOURCE_DIR) / ".." / "shared" / "data";
  const std::filesystem::path log_path = data / "carmen" / "intel-raw.clf";
  if (!std::filesystem::exists(log_path)) {
    fmt::print("{}: {} is absent; nothing to measure\n", bench, log_path.string());
    *status = 0;
    return std::nullopt;
  }
  DiagnosticList d;
  IntelLog out;
  if (!read_carmen_log(log_path, &out.log, d) ||
      !slam::read_relations(data / "relations" / "intel.relations", &out.relations, d)) {
    fmt::print(stderr, "{}", d.to_string());
    *status = 1;
    return std::nullopt;
  }
  return out;
}

}  // namespace storey::bench
