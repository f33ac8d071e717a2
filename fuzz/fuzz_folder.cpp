// libFuzzer target for program folders in the reference's layout: the input is a folder's files, metadata.json
// first, each further file after a line "----- NAME" (tests/data/fuzz/folder/ holds seeds written so). Parsed,
// checked and compiled as `rekep run --program FOLDER` does, and metadata.json's init_keypoint_positions read.
// It must never crash, hang, leak or trip UBSan: bad input ends in a LangError or std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lang/program.hpp"
#include "runner/folder_keypoints.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rekep::lang::FolderFiles files;
  std::string name = "metadata.json";
  std::size_t pos = 0;
  while (true) {
    const std::size_t marker = text.find("\n----- ", pos);
    files[name] += text.substr(pos, marker == std::string::npos ? std::string::npos : marker - pos);
    if (marker == std::string::npos) break;
    const std::size_t eol = text.find('\n', marker + 7);
    name = text.substr(marker + 7, eol == std::string::npos ? std::string::npos : eol - marker - 7);
    if (eol == std::string::npos) break;
    pos = eol + 1;
  }
  try {
    rekep::lang::parse_folder(files, "fuzz");
  } catch (const rekep::lang::LangError&) {
  }
  try {
    rekep::runner::parse_init_keypoints(files["metadata.json"], "fuzz/metadata.json");
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
