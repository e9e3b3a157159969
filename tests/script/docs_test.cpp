// The language reference documents every element kind and parameter of the schema, and every
// ```scene snippet in it compiles (the validator test checks their glTF too).
#include <gtest/gtest.h>

#include "storey/script/schema.hpp"
#include "test_util.hpp"

namespace storey::script {
namespace {

std::string reference() {
  std::string error;
  auto text = read_file(STOREY_SOURCE_DIR "/docs/scene-language.md", &error);
  EXPECT_TRUE(text) << error;
  return text.value_or("");
}

TEST(Docs, EveryKindAndParameterIsDocumented) {
  const std::string doc = reference();
  for (const KindSpec& kind : element_kinds()) {
    const std::string heading = "### " + kind.name;
    const std::size_t at = doc.find(heading + "\n");
    ASSERT_NE(at, std::string::npos) << "no section '" << heading << "'";
    const std::size_t end = doc.find("\n### ", at + 1);
    const std::string section =
        doc.substr(at, end == std::string::npos ? std::string::npos : end - at);
    for (const ParamSpec& p : kind.params) {
      EXPECT_NE(section.find("| `" + p.name + "` |"), std::string::npos)
          << kind.name << "." << p.name << " is not documented";
    }
  }
}

TEST(Docs, EverySnippetCompiles) {
  const std::string doc = reference();
  const auto dir = testing::temp_dir("docs");
  std::size_t pos = 0;
  int snippets = 0;
  std::vector<std::filesystem::path> mains;
  while ((pos = doc.find("```scene", pos)) != std::string::npos) {
    const std::size_t line_end = doc.find('\n', pos);
    const std::size_t close = doc.find("\n```", line_end);
    std::string name = doc.substr(pos + 8, line_end - pos - 8);
    while (!name.empty() && name.front() == ' ') name.erase(0, 1);
    const auto file =
        dir / (name.empty() ? "snippet" + std::to_string(++snippets) + ".scene" : name);
    testing::write(file, doc.substr(line_end + 1, close - line_end));
    if (name.empty()) mains.push_back(file);
    pos = close + 4;
  }
  EXPECT_GE(mains.size(), 10u);
  for (const auto& file : mains) {
    DiagnosticList d;
    auto scene = load_scene(file, LoadOptions{}, d);
    ASSERT_TRUE(scene) << file << "\n" << d.to_string();
    EXPECT_TRUE(compile_scene(*scene, CompileOptions{}, d)) << file << "\n" << d.to_string();
  }
}

}  // namespace
}  // namespace storey::script
