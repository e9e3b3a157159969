// Keeping a command's outputs from destroying its inputs, and its temporary outputs from
// outliving it: an output may not be one of the files it is made from, and a SIGINT or SIGTERM
// removes every temporary file and directory (AtomicFileWriter's, StagingDirectory's, a video
// being encoded) before the process ends.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

namespace storey {

enum class OutputKind {
  kFile,       // written whole, then renamed over the path
  kDirectory,  // made whole beside the path, then moved over it (what was there goes)
};

// The input that writing `output` would destroy: an input that is the same file (through any
// path, symbolic link or hard link), or, for a directory output, an input inside it or the
// directory itself. std::nullopt when writing destroys none of them.
std::optional<std::filesystem::path> input_destroyed_by(
    const std::filesystem::path& output, OutputKind kind,
    const std::vector<std::filesystem::path>& inputs);

// The temporary outputs that a SIGINT or SIGTERM removes. AtomicFileWriter and StagingDirectory
// register theirs; other writers of temporaries (the video encoder) do the same.
void register_temporary(const std::filesystem::path& path);
void unregister_temporary(const std::filesystem::path& path);

// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread and in every thread it starts later,
// and starts a thread that waits for them: it removes the registered temporaries and ends the
// process by the same signal (the shell sees 128 + its number). Call once, first in main(),
// before any thread exists. The registry is the process's one piece of global state, as
// signals are the process's.
void remove_temporaries_on_signal();

}  // namespace storey
