#include "storey/renderer/frame_writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "renderer_test_util.hpp"
#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey::renderer {
namespace {

namespace fs = std::filesystem;

Frame synthetic(std::size_t index, int w, int h) {
  Frame f;
  f.index = index;
  f.width = w;
  f.height = h;
  const auto n = static_cast<std::size_t>(w * h);
  f.color.assign(n * 4, 0);
  f.depth.assign(n, 0.0f);
  f.labels.assign(n * 4, 0);
  for (std::size_t i = 0; i < n; ++i) {
    f.color[i * 4] = static_cast<std::uint8_t>(index * 20);  // red grows with the index
    f.color[i * 4 + 3] = 255;
    f.depth[i] = 3.0f + 0.0004f * static_cast<float>(i % 3);  // 3.0000, 3.0004, 3.0008 m
    f.labels[i * 4 + 1] = 200;
  }
  f.depth[0] = 0.0f;    // nothing seen
  f.depth[1] = 100.0f;  // beyond 65.535 m: clamped
  return f;
}

fs::path fresh(const std::string& name) {
  const fs::path dir = storey::scratch_path(name);
  fs::remove_all(dir);
  return dir;
}

TEST(FrameWriter, WritesColourDepthAndLabelImages) {
  const fs::path dir = fresh("storey_writer_images");
  FrameOutputOptions o;
  o.directory = dir;
  o.depth = true;
  o.labels = true;
  o.threads = 2;
  Diagnostic error;
  auto w = FrameWriter::create(o, 32, 24, &error);
  ASSERT_TRUE(w) << error.message;
  for (std::size_t i = 5; i < 9; ++i) w->write(synthetic(i, 32, 24));
  ASSERT_TRUE(w->finish(&error)) << error.message;
  for (std::size_t i = 5; i < 9; ++i) {
    cv::Mat color = cv::imread((dir / FrameWriter::file_name("frame", i, ".png")).string());
    ASSERT_FALSE(color.empty());
    EXPECT_EQ(color.at<cv::Vec3b>(0, 0)[2], i * 20);  // red, in OpenCV's BGR
    cv::Mat mm = cv::imread((dir / FrameWriter::file_name("depth", i, ".png")).string(),
                            cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mm.type(), CV_16UC1);
    EXPECT_EQ(mm.at<std::uint16_t>(0, 0), 0);
    EXPECT_EQ(mm.at<std::uint16_t>(0, 1), 65535);
    EXPECT_EQ(mm.at<std::uint16_t>(0, 2), 3001);  // 3.0008 m
    EXPECT_EQ(mm.at<std::uint16_t>(0, 3), 3000);
    cv::Mat metres = cv::imread((dir / FrameWriter::file_name("depth", i, ".tiff")).string(),
                                cv::IMREAD_UNCHANGED);
    ASSERT_EQ(metres.type(), CV_32FC1);
    EXPECT_FLOAT_EQ(metres.at<float>(0, 4), 3.0004f);
    cv::Mat labels = cv::imread((dir / FrameWriter::file_name("labels", i, ".png")).string());
    EXPECT_EQ(labels.at<cv::Vec3b>(3, 3)[1], 200);
  }
  // Nothing temporary is left behind (temporary files start with a dot).
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
}

TEST(FrameWriter, WritesAnH264VideoOnlyWhenFinished) {
  const fs::path dir = fresh("storey_writer_video");
  fs::create_directories(dir);
  FrameOutputOptions o;
  o.video = dir / "walk.mp4";
  o.fps = 10;
  Diagnostic error;
  {
    auto w = FrameWriter::create(o, 64, 48, &error);
    ASSERT_TRUE(w) << error.message;
    for (std::size_t i = 0; i < 12; ++i) w->write(synthetic(i, 64, 48));
    // Destroyed without finish(): no video, no temporary file.
  }
  EXPECT_FALSE(fs::exists(o.video));
  EXPECT_TRUE(fs::is_empty(dir));
  auto w = FrameWriter::create(o, 64, 48, &error);
  ASSERT_TRUE(w) << error.message;
  for (std::size_t i = 0; i < 12; ++i) w->write(synthetic(i, 64, 48));
  ASSERT_TRUE(w->finish(&error)) << error.message;
  cv::VideoCapture video(o.video.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), 12);
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_WIDTH)), 64);
  const double fourcc = video.get(cv::CAP_PROP_FOURCC);
  const auto code = static_cast<std::uint32_t>(fourcc);
  const std::string name{static_cast<char>(code & 0xff), static_cast<char>(code >> 8 & 0xff),
                         static_cast<char>(code >> 16 & 0xff), static_cast<char>(code >> 24)};
  EXPECT_TRUE(name == "avc1" || name == "h264" || name == "H264") << name;
  // yuv420p: the avcC box's profile is Baseline, Main, Extended or High (4:2:0 only), not High
  // 4:2:2 (122) or High 4:4:4 (244).
  std::string why;
  const std::optional<std::string> bytes = read_file(o.video, &why);
  ASSERT_TRUE(bytes) << why;
  const std::size_t avcc = bytes->find("avcC");
  ASSERT_NE(avcc, std::string::npos);
  const int profile = static_cast<unsigned char>((*bytes)[avcc + 5]);
  EXPECT_TRUE(profile == 66 || profile == 77 || profile == 88 || profile == 100) << profile;
}

TEST(FrameWriter, UnwritablePlacesAreClearErrors) {
  const fs::path dir = fresh("storey_writer_errors");
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "file", "x", &why));
  FrameOutputOptions o;
  o.directory = dir / "file" / "frames";  // below a regular file
  Diagnostic error;
  EXPECT_FALSE(FrameWriter::create(o, 8, 8, &error));
  EXPECT_NE(error.message.find("cannot create the output directory"), std::string::npos)
      << error.message;
  FrameOutputOptions v;
  v.video = dir / "missing" / "walk.mp4";
  EXPECT_FALSE(FrameWriter::create(v, 8, 8, &error));
  EXPECT_EQ(error.location.path, v.video.string());
  v.video = dir / "walk.mp4";
  EXPECT_FALSE(FrameWriter::create(v, 9, 8, &error));
  EXPECT_NE(error.message.find("even width and height"), std::string::npos);
}

}  // namespace
}  // namespace storey::renderer
