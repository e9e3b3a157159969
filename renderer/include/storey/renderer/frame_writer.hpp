// Writes rendered frames on worker threads while the renderer goes on: colour PNGs, depth as
// 16-bit PNG in millimetres and as 32-bit float TIFF in metres, label PNGs, an MP4 video
// (H.264, yuv420p, through OpenCV's FFmpeg back end), and real | rendered side-by-side images.
// Every file is written to a temporary name and renamed when complete.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/renderer.hpp"

namespace storey::renderer {

struct FrameOutputOptions {
  std::filesystem::path directory;  // created if missing; empty: no image files
  bool color = true;                // frame_NNNNNN.png
  bool depth = false;               // depth_NNNNNN.png (uint16 mm) and depth_NNNNNN.tiff (float m)
  bool labels = false;              // labels_NNNNNN.png
  std::filesystem::path video;      // an .mp4 file; empty: no video
  double fps = 30.0;
  // Side by side: real_images[frame index - first_frame] is drawn left of the rendering, scaled
  // to the rendering's size, in the PNGs and the video.
  std::vector<std::filesystem::path> real_images;
  std::size_t first_frame = 0;
  int threads = 0;  // encoding threads; 0: one fewer than the machine's cores, at least one
};

// Whether an MP4 file is whole: its boxes tile the file and hold the media data and the index
// (moov), which the encoder writes last. False with *why saying what is missing.
bool mp4_is_complete(const std::filesystem::path& file, std::string* why);

class FrameWriter {
 public:
  // Checks that the directory and the video can be written; nullptr with *error if not.
  static std::unique_ptr<FrameWriter> create(const FrameOutputOptions& options, int width,
                                             int height, Diagnostic* error);
  ~FrameWriter();  // without a successful finish(), removes the unfinished video
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Queues a frame (frames must come in index order for the video); blocks while the queue is
  // full. After an error, frames are dropped and finish() reports it.
  void write(Frame&& frame);
  // Waits for all frames, closes and renames the video; false with *error on the first failure.
  bool finish(Diagnostic* error);

  // The name of frame index's file of a kind ("frame", "depth", "labels") and extension.
  static std::string file_name(const std::string& kind, std::size_t index, const char* extension);

 private:
  struct Impl;
  FrameWriter();
  std::unique_ptr<Impl> impl_;
};

}  // namespace storey::renderer
