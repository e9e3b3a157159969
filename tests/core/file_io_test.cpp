// Whole-file reads and atomic writes.
#include "storey/core/file_io.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <filesystem>
#include "scratch_path.hpp"

namespace storey {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = storey::scratch_path("storey_file_io_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(FileIo, WritesAndReadsBack) {
  const auto dir = temp_dir("roundtrip");
  std::string error;
  ASSERT_TRUE(write_file_atomically(dir / "a.bin", std::string("x\0y", 3), &error)) << error;
  const auto bytes = read_file(dir / "a.bin", &error);
  ASSERT_TRUE(bytes);
  EXPECT_EQ(*bytes, std::string("x\0y", 3));
}

TEST(FileIo, ReadingAMissingFileSaysWhy) {
  std::string error;
  EXPECT_FALSE(read_file("/nonexistent/storey/file", &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

TEST(FileIo, ReadingADirectoryIsAnError) {
  std::string error;
  EXPECT_FALSE(read_file(temp_dir("dir"), &error));
  EXPECT_NE(error.find("directory"), std::string::npos);
}

TEST(FileIo, ATruncatedGzipFileGivesAWarningAndItsLinesUpToThere) {
  const auto dir = temp_dir("gzip");
  std::string text;
  for (int i = 0; i < 2000; ++i) text += "line " + std::to_string(i) + " of a log\n";
  gzFile gz = gzopen((dir / "whole.gz").c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  gzclose(gz);
  std::string why;
  const std::optional<std::string> bytes = read_file(dir / "whole.gz", &why);
  ASSERT_TRUE(bytes);
  ASSERT_TRUE(write_file_atomically(dir / "cut.gz", bytes->substr(0, bytes->size() / 2), &why));
  EXPECT_EQ(read_text_file(dir / "whole.gz", &why), text);
  // Without a place to say so, a truncated file is an error.
  EXPECT_FALSE(read_text_file(dir / "cut.gz", &why));
  EXPECT_EQ(why, "the compressed data end early (a truncated file)");
  DiagnosticList diagnostics;
  int lines = 0;
  EXPECT_TRUE(for_each_line(dir / "cut.gz", diagnostics,
                            [&](std::uint32_t number, const std::string& line) {
                              EXPECT_EQ(static_cast<int>(number), lines + 1);
                              EXPECT_FALSE(line.empty());
                              ++lines;
                              return true;
                            }));
  EXPECT_GT(lines, 10);
  EXPECT_LT(lines, 2000);
  EXPECT_FALSE(diagnostics.has_errors()) << diagnostics.to_string();
  EXPECT_NE(diagnostics.to_string().find("cut.gz: warning: the compressed data end early"),
            std::string::npos)
      << diagnostics.to_string();
}

// A gzip file of `text` written with zlib.
void write_gzip(const std::filesystem::path& path, const std::string& text,
                const char* mode = "wb") {
  gzFile gz = gzopen(path.c_str(), mode);
  ASSERT_NE(gz, nullptr);
  for (std::size_t at = 0; at < text.size(); at += 1 << 20) {
    const std::size_t n = std::min<std::size_t>(1 << 20, text.size() - at);
    ASSERT_EQ(gzwrite(gz, text.data() + at, static_cast<unsigned>(n)), static_cast<int>(n));
  }
  gzclose(gz);
}

TEST(FileIo, ALineLongerThanTheLimitIsAnErrorPlainOrGzip) {
  const auto dir = temp_dir("long");
  // 20 MiB of one line, a few kB compressed: it is not held whole to find that out.
  const std::string text = "first line\nFLASER " + std::string(20 << 20, '1') + "\nlast\n";
  write_gzip(dir / "bomb.gz", text);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "long.txt", text, &why));
  for (const char* name : {"bomb.gz", "long.txt"}) {
    DiagnosticList diagnostics;
    std::vector<std::string> lines;
    EXPECT_FALSE(for_each_line(dir / name, diagnostics, [&](std::uint32_t, const std::string& l) {
      lines.push_back(l);
      return true;
    }));
    EXPECT_EQ(lines, std::vector<std::string>{"first line"});
    EXPECT_NE(diagnostics.to_string().find(std::string(name) +
                                           ":2:1: error: line longer than 16777216 bytes"),
              std::string::npos)
        << diagnostics.to_string();
  }
  // A limit of its own.
  LineLimits limits;
  limits.max_line_bytes = 4;
  DiagnosticList diagnostics;
  EXPECT_FALSE(for_each_line_of(
      "abc\nabcd\nabcde\n", "mem", diagnostics,
      [](std::uint32_t, const std::string&) { return true; }, limits));
  EXPECT_NE(diagnostics.to_string().find("mem:3:1: error: line longer than 4 bytes"),
            std::string::npos)
      << diagnostics.to_string();
}

TEST(FileIo, GzipMembersOneAfterAnotherAreOneText) {
  const auto dir = temp_dir("members");
  write_gzip(dir / "two.gz", "one\ntwo\n");
  write_gzip(dir / "two.gz", "three\n", "ab");
  DiagnosticList diagnostics;
  std::vector<std::string> lines;
  EXPECT_TRUE(for_each_line(dir / "two.gz", diagnostics, [&](std::uint32_t, const std::string& l) {
    lines.push_back(l);
    return true;
  }));
  EXPECT_EQ(lines, (std::vector<std::string>{"one", "two", "three"}));
  EXPECT_FALSE(diagnostics.has_errors()) << diagnostics.to_string();
}

TEST(AtomicFileWriter, LeavesNothingBehindWithoutCommit) {
  const auto dir = temp_dir("abandon");
  {
    AtomicFileWriter writer(dir / "out.glb");
    std::string error;
    ASSERT_TRUE(writer.open(&error));
    ASSERT_TRUE(writer.write("partial", &error));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(AtomicFileWriter, ReplacesAnExistingFileOnlyOnCommit) {
  const auto dir = temp_dir("replace");
  std::string error;
  ASSERT_TRUE(write_file_atomically(dir / "f", "old", &error));
  AtomicFileWriter writer(dir / "f");
  ASSERT_TRUE(writer.open(&error));
  ASSERT_TRUE(writer.write("new", &error));
  EXPECT_EQ(*read_file(dir / "f", &error), "old");
  ASSERT_TRUE(writer.commit(&error));
  EXPECT_EQ(*read_file(dir / "f", &error), "new");
  struct stat st {};
  ASSERT_EQ(::stat((dir / "f").c_str(), &st), 0);
  EXPECT_NE(st.st_mode & S_IRGRP, 0u);  // not mkstemp's 0600
}

TEST(AtomicFileWriter, FailsClearlyInAMissingDirectory) {
  std::string error;
  EXPECT_FALSE(write_file_atomically("/nonexistent/storey/out.glb", "x", &error));
  EXPECT_NE(error.find("cannot write"), std::string::npos);
}

}  // namespace
}  // namespace storey
