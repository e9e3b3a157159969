#include "storey/renderer/frame_writer.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <limits>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "image_header.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/output_safety.hpp"

namespace storey::renderer {
namespace {

// Pixels of a real image of a side-by-side comparison (the loader's default for one texture).
constexpr std::uint64_t kMaxRealImagePixels = std::uint64_t{16384} * 16384;

// A real image read as BGR: only a regular file (a FIFO would block cv::imread), its size
// checked in its header where the format is known, and OpenCV's exceptions kept inside.
cv::Mat read_real_image(const std::filesystem::path& path, std::string* why) {
  const std::optional<std::string> bytes = read_file(path, why);
  if (!bytes) return {};
  if (bytes->size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    *why = "the image is larger than 2 GiB";
    return {};
  }
  const auto* data = reinterpret_cast<const unsigned char*>(bytes->data());
  if (const std::optional<detail::ImageSize> size = detail::image_size(data, bytes->size());
      size && size->width * size->height > kMaxRealImagePixels) {
    *why = fmt::format("the image is {} x {} pixels; at most {} are read", size->width,
                       size->height, kMaxRealImagePixels);
    return {};
  }
  cv::Mat image;
  try {
    image = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes->size()), CV_8UC1, const_cast<unsigned char*>(data)),
        cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) *why = "cannot decode the image";
  return image;
}

// A bounded queue of shared frames; pop() returns nullptr once closed and empty.
class FrameQueue {
 public:
  explicit FrameQueue(std::size_t capacity) : capacity_(capacity) {}
  void push(std::shared_ptr<const Frame> frame) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_; });
    items_.push_back(std::move(frame));
    not_empty_.notify_one();
  }
  std::shared_ptr<const Frame> pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return nullptr;
    auto frame = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return frame;
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::deque<std::shared_ptr<const Frame>> items_;
  bool closed_ = false;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
};

cv::Mat bgr_of(const std::vector<std::uint8_t>& rgba, int width, int height) {
  const cv::Mat view(height, width, CV_8UC4, const_cast<std::uint8_t*>(rgba.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}

}  // namespace

struct FrameWriter::Impl {
  FrameOutputOptions options;
  int width = 0, height = 0;
  std::unique_ptr<FrameQueue> images, video_frames;
  std::vector<std::thread> workers;
  std::thread video_thread;
  cv::VideoWriter video;
  std::filesystem::path video_temporary;
  std::mutex error_mutex;
  Diagnostic error;
  bool failed = false, finished = false;

  void fail(const std::filesystem::path& path, std::string message) {
    std::lock_guard lock(error_mutex);
    if (!failed) error = {Severity::kError, {path.string(), 0, 0}, std::move(message)};
    failed = true;
  }
  bool has_failed() {
    std::lock_guard lock(error_mutex);
    return failed;
  }

  // The colour image as written: the rendering, or real | rendering.
  cv::Mat composed(const Frame& f) {
    cv::Mat rendered = bgr_of(f.color, f.width, f.height);
    if (options.real_images.empty()) return rendered;
    const std::size_t i = f.index - options.first_frame;
    std::string why = "cannot read the image";
    cv::Mat real =
        i < options.real_images.size() ? read_real_image(options.real_images[i], &why) : cv::Mat();
    if (real.empty()) {
      fail(i < options.real_images.size() ? options.real_images[i] : std::filesystem::path("?"),
           why);
      return rendered;
    }
    cv::resize(real, real, rendered.size(), 0, 0, cv::INTER_AREA);
    cv::Mat both;
    cv::hconcat(real, rendered, both);
    return both;
  }

  void write_image(const std::string& name, const cv::Mat& image,
                   const std::vector<int>& params = {}) {
    std::vector<std::uint8_t> bytes;
    const std::string extension = std::filesystem::path(name).extension().string();
    if (!cv::imencode(extension, image, bytes, params)) {
      fail(options.directory / name, "cannot encode the image");
      return;
    }
    std::string why;
    if (!write_file_atomically(
            options.directory / name,
            std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), &why))
      fail(options.directory / name, why);
  }

  void image_worker() {
    while (auto frame = images->pop()) {
      if (has_failed()) continue;
      const Frame& f = *frame;
      if (options.color && !f.color.empty())
        write_image(file_name("frame", f.index, ".png"), composed(f),
                    {cv::IMWRITE_PNG_COMPRESSION, 1});
      if (options.depth && !f.depth.empty()) {
        const cv::Mat metres(f.height, f.width, CV_32FC1, const_cast<float*>(f.depth.data()));
        cv::Mat millimetres(f.height, f.width, CV_16UC1);
        for (int y = 0; y < f.height; ++y) {
          const float* in = metres.ptr<float>(y);
          auto* out = millimetres.ptr<std::uint16_t>(y);
          for (int x = 0; x < f.width; ++x)
            out[x] =
                static_cast<std::uint16_t>(std::clamp(std::lround(in[x] * 1000.0f), 0L, 65535L));
        }
        write_image(file_name("depth", f.index, ".png"), millimetres,
                    {cv::IMWRITE_PNG_COMPRESSION, 1});
        write_image(file_name("depth", f.index, ".tiff"), metres);
      }
      if (options.labels && !f.labels.empty())
        write_image(file_name("labels", f.index, ".png"), bgr_of(f.labels, f.width, f.height),
                    {cv::IMWRITE_PNG_COMPRESSION, 1});
    }
  }

  void video_worker() {
    while (auto frame = video_frames->pop()) {
      if (has_failed()) continue;
      video.write(composed(*frame));
    }
  }
};

FrameWriter::FrameWriter() : impl_(new Impl) {}

FrameWriter::~FrameWriter() {
  Impl& m = *impl_;
  if (m.images) m.images->close();
  if (m.video_frames) m.video_frames->close();
  for (std::thread& t : m.workers) t.join();
  if (m.video_thread.joinable()) m.video_thread.join();
  if (m.video.isOpened()) m.video.release();
  if (!m.finished && !m.video_temporary.empty()) {
    std::error_code ec;
    std::filesystem::remove(m.video_temporary, ec);
    unregister_temporary(m.video_temporary);
  }
}

std::string FrameWriter::file_name(const std::string& kind, std::size_t index,
                                   const char* extension) {
  return fmt::format("{}_{:06d}{}", kind, index, extension);
}

std::unique_ptr<FrameWriter> FrameWriter::create(const FrameOutputOptions& options, int width,
                                                 int height, Diagnostic* error) {
  std::unique_ptr<FrameWriter> w(new FrameWriter());
  Impl& m = *w->impl_;
  m.options = options;
  m.width = width;
  m.height = height;
  const bool images =
      !options.directory.empty() && (options.color || options.depth || options.labels);
  if (images) {
    std::error_code ec;
    std::filesystem::create_directories(options.directory, ec);
    if (ec || !std::filesystem::is_directory(options.directory)) {
      *error = {Severity::kError,
                {options.directory.string(), 0, 0},
                fmt::format("cannot create the output directory{}", ec ? ": " + ec.message() : "")};
      return nullptr;
    }
    AtomicFileWriter probe(options.directory / ".storey-write-test");
    std::string why;
    if (!probe.open(&why)) {
      *error = {Severity::kError,
                {options.directory.string(), 0, 0},
                fmt::format("the output directory is not writable: {}", why)};
      return nullptr;
    }
  }
  if (!options.video.empty()) {
    if (width % 2 != 0 || height % 2 != 0) {
      *error = {Severity::kError,
                {options.video.string(), 0, 0},
                fmt::format("H.264 video in yuv420p needs an even width and height, not {}x{}",
                            width, height)};
      return nullptr;
    }
    const std::filesystem::path dir =
        options.video.has_parent_path() ? options.video.parent_path() : std::filesystem::path(".");
    m.video_temporary =
        dir / fmt::format(".{}.{}.tmp.mp4", options.video.filename().string(), ::getpid());
    const int frame_width = options.real_images.empty() ? width : 2 * width;
    register_temporary(m.video_temporary);
    m.video.open(m.video_temporary.string(), cv::CAP_FFMPEG,
                 cv::VideoWriter::fourcc('a', 'v', 'c', '1'), options.fps,
                 cv::Size(frame_width, height), true);
    if (!m.video.isOpened()) {
      std::error_code ec;
      std::filesystem::remove(m.video_temporary, ec);
      unregister_temporary(m.video_temporary);
      m.video_temporary.clear();
      *error = {Severity::kError,
                {options.video.string(), 0, 0},
                "cannot write an H.264 MP4 here (the directory is missing or not writable, or "
                "OpenCV's FFmpeg has no H.264 encoder)"};
      return nullptr;
    }
  }
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
  if (images) {
    m.images = std::make_unique<FrameQueue>(static_cast<std::size_t>(2 * threads + 2));
    for (int i = 0; i < threads; ++i) m.workers.emplace_back([&m] { m.image_worker(); });
  }
  if (m.video.isOpened()) {
    m.video_frames = std::make_unique<FrameQueue>(8);
    m.video_thread = std::thread([&m] { m.video_worker(); });
  }
  return w;
}

void FrameWriter::write(Frame&& frame) {
  Impl& m = *impl_;
  if (m.has_failed()) return;
  auto shared = std::make_shared<const Frame>(std::move(frame));
  if (m.images) m.images->push(shared);
  if (m.video_frames) m.video_frames->push(shared);
}

bool FrameWriter::finish(Diagnostic* error) {
  Impl& m = *impl_;
  if (m.images) m.images->close();
  if (m.video_frames) m.video_frames->close();
  for (std::thread& t : m.workers) t.join();
  m.workers.clear();
  if (m.video_thread.joinable()) m.video_thread.join();
  if (m.video.isOpened()) m.video.release();
  if (m.has_failed()) {
    *error = m.error;
    return false;
  }
  if (!m.video_temporary.empty()) {
    // OpenCV's writer reports no error from its last writes: a full disk leaves an MP4 without
    // its index (the moov box, written at the end). Only a whole file is renamed into place.
    std::string why;
    if (!mp4_is_complete(m.video_temporary, &why)) {
      *error = {Severity::kError,
                {m.options.video.string(), 0, 0},
                fmt::format("the video could not be written whole ({}; is the disk full?)", why)};
      return false;
    }
    std::error_code ec;
    std::filesystem::rename(m.video_temporary, m.options.video, ec);
    if (ec) {
      *error = {Severity::kError,
                {m.options.video.string(), 0, 0},
                fmt::format("cannot rename the finished video: {}", ec.message())};
      return false;
    }
  }
  m.finished = true;
  unregister_temporary(m.video_temporary);
  return true;
}

bool mp4_is_complete(const std::filesystem::path& file, std::string* why) {
  std::FILE* in = std::fopen(file.c_str(), "rb");
  if (in == nullptr) {
    *why = "cannot read it back";
    return false;
  }
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  std::uintmax_t at = 0;
  bool moov = false, mdat = false;
  // The file is a sequence of boxes: a 32-bit big-endian size (1: a 64-bit size follows; 0: to
  // the end), a 4-letter type. Complete when they tile the file and the index is among them.
  while (!ec && at < size) {
    unsigned char header[16];
    if (std::fseek(in, static_cast<long>(at), SEEK_SET) != 0 || std::fread(header, 1, 8, in) != 8)
      break;
    std::uint64_t box = (std::uint64_t{header[0]} << 24) | (std::uint64_t{header[1]} << 16) |
                        (std::uint64_t{header[2]} << 8) | header[3];
    const std::string type(reinterpret_cast<const char*>(header + 4), 4);
    if (box == 1) {
      if (std::fread(header + 8, 1, 8, in) != 8) break;
      box = 0;
      for (int i = 8; i < 16; ++i) box = (box << 8) | header[i];
    } else if (box == 0) {
      box = size - at;
    }
    if (box < 8 || box > size - at) break;
    moov = moov || type == "moov";
    mdat = mdat || type == "mdat";
    at += box;
  }
  std::fclose(in);
  if (at == size && moov && mdat) return true;
  *why = !moov ? "the MP4 has no index (moov box)" : "the MP4 ends inside a box";
  return false;
}

}  // namespace storey::renderer
