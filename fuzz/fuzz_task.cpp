// libFuzzer target for task.yaml: parsed as `rekep run --task DIR` does, in a folder that holds an (empty)
// scene.xml so a `scene: scene.xml` line passes and the rest of the file is read. It must never crash, hang,
// leak or trip UBSan: bad input ends in a TaskError.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "sim/task.hpp"

namespace fs = std::filesystem;

namespace {

// The task folder, removed when the fuzzer exits.
struct Folder {
  fs::path path = fs::temp_directory_path() / ("rekep_fuzz_task_" + std::to_string(::getpid()));
  Folder() {
    fs::create_directories(path);
    std::ofstream(path / "scene.xml") << "<mujoco/>\n";
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Folder dir;
  try {
    rekep::sim::parse_task(std::string(reinterpret_cast<const char*>(data), size), dir.path);
  } catch (const rekep::sim::TaskError&) {
  }
  return 0;
}
