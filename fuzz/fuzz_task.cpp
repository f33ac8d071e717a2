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

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("rekep_fuzz_task_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "scene.xml") << "<mujoco/>\n";
    return d;
  }();
  try {
    rekep::sim::parse_task(std::string(reinterpret_cast<const char*>(data), size), dir);
  } catch (const rekep::sim::TaskError&) {
  }
  return 0;
}
