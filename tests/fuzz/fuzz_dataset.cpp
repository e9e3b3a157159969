// libFuzzer harness: the dataset's small files on arbitrary bytes. The first byte chooses the
// file (imu.csv, stereo/frames.csv, calib.yaml, truth/poses.csv, dataset.yaml), the rest is its
// text, written into a directory of this process (the readers read files) and read back.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"

namespace {

const std::filesystem::path& directory() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("storey_fuzz_dataset_" + std::to_string(getpid()));
    std::filesystem::create_directories(d / "stereo");
    std::filesystem::create_directories(d / "truth");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const char* files[] = {"imu.csv", "stereo/frames.csv", "calib.yaml", "truth/poses.csv",
                         "dataset.yaml"};
  const int which = data[0] % 5;
  const std::filesystem::path file = directory() / files[which];
  std::string why;
  if (!storey::write_file_atomically(file, text, &why)) return 0;
  storey::Dataset d;
  storey::DiagnosticList diagnostics;
  switch (which) {
    case 0:
      storey::read_imu_csv(file, &d, diagnostics);
      break;
    case 1:
      storey::read_stereo_csv(file, &d, diagnostics);
      break;
    case 2:
      storey::read_calibration_yaml(file, &d.calibration, diagnostics);
      break;
    case 3:
      storey::read_truth_csv(file, &d, diagnostics);
      break;
    default:
      storey::read_dataset(directory(), diagnostics);
      break;
  }
  return 0;
}
