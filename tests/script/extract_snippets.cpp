// Writes the ```scene code blocks of a markdown file into a directory, one file each, and
// prints their paths. A block opened with ```scene NAME.scene is written under that name (so
// that a later block can include it) and is not listed as a main script.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "storey/core/file_io.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: extract_snippets DOC.md OUTDIR\n");
    return 2;
  }
  std::string error;
  const std::optional<std::string> text = storey::read_file(argv[1], &error);
  if (!text) {
    std::fprintf(stderr, "%s: error: %s\n", argv[1], error.c_str());
    return 2;
  }
  const std::filesystem::path out = argv[2];
  std::size_t pos = 0;
  int count = 0;
  while (true) {
    const std::size_t open = text->find("```scene", pos);
    if (open == std::string::npos) break;
    const std::size_t line_end = text->find('\n', open);
    const std::size_t close = text->find("\n```", line_end);
    if (line_end == std::string::npos || close == std::string::npos) break;
    std::string info = text->substr(open + 8, line_end - open - 8);
    while (!info.empty() && info.front() == ' ') info.erase(0, 1);
    while (!info.empty() && (info.back() == ' ' || info.back() == '\r')) info.pop_back();
    const std::string body = text->substr(line_end + 1, close - line_end);
    const bool named = !info.empty();
    const std::filesystem::path file =
        out / (named ? info : fmt::format("snippet{:03}.scene", ++count));
    if (!storey::write_file_atomically(file, body, &error)) {
      std::fprintf(stderr, "%s: error: %s\n", file.c_str(), error.c_str());
      return 2;
    }
    if (!named) std::printf("%s\n", file.c_str());
    pos = close + 4;
  }
  return 0;
}
