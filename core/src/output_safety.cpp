// Outputs that never destroy inputs, and temporaries that a signal removes (output_safety.hpp).
#include "storey/core/output_safety.hpp"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <csignal>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

namespace storey {
namespace {

namespace fs = std::filesystem;

// The absolute path with links resolved as far as it exists, without a trailing separator.
fs::path resolved(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  if (p.filename().empty() && p.has_parent_path()) p = p.parent_path();
  return p;
}

// Whether `path` is `directory` or lies below it.
bool within(const fs::path& directory, const fs::path& path) {
  auto d = directory.begin();
  auto p = path.begin();
  for (; d != directory.end(); ++d, ++p) {
    if (p == path.end() || *d != *p) return false;
  }
  return true;
}

struct Temporaries {
  std::mutex mutex;
  std::vector<fs::path> paths;
};

Temporaries& temporaries() {
  static Temporaries registry;
  return registry;
}

sigset_t cleanup_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

void wait_and_clean_up() {
  const sigset_t set = cleanup_signals();
  int signal_number = 0;
  if (sigwait(&set, &signal_number) != 0) return;
  {
    Temporaries& registry = temporaries();
    std::lock_guard<std::mutex> lock(registry.mutex);
    // A writer may still be adding files to a directory: remove it until it stays gone.
    for (const fs::path& p : registry.paths) {
      std::error_code ec;
      for (int attempt = 0; attempt < 5 && fs::exists(fs::symlink_status(p, ec)); ++attempt)
        fs::remove_all(p, ec);
    }
    registry.paths.clear();
    // The lock stays held: no writer registers or commits while the process ends.
    std::signal(signal_number, SIG_DFL);
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    raise(signal_number);
  }
}

}  // namespace

std::optional<fs::path> input_destroyed_by(const fs::path& output, OutputKind kind,
                                           const std::vector<fs::path>& inputs) {
  const fs::path out = resolved(output);
  std::error_code ec;
  const bool out_exists = fs::exists(output, ec);
  for (const fs::path& input : inputs) {
    const fs::path in = resolved(input);
    if (kind == OutputKind::kDirectory ? within(out, in) : out == in) return input;
    if (out_exists && fs::exists(input, ec) && fs::equivalent(output, input, ec)) return input;
  }
  return std::nullopt;
}

void register_temporary(const fs::path& path) {
  Temporaries& registry = temporaries();
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.paths.push_back(path);
}

void unregister_temporary(const fs::path& path) {
  Temporaries& registry = temporaries();
  std::lock_guard<std::mutex> lock(registry.mutex);
  auto found = std::find(registry.paths.begin(), registry.paths.end(), path);
  if (found != registry.paths.end()) registry.paths.erase(found);
}

void remove_temporaries_on_signal() {
  const sigset_t set = cleanup_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread(wait_and_clean_up).detach();
}

}  // namespace storey
