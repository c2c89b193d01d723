// Helpers of the CLI's unit tests: a reference file written from text into a temporary
// directory and read back as `check` and `pin` read it.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "cli/check/reference_file.h"

namespace gearrattle::cli::testing {

// Writes `text` as `file_name` in a directory of this process and returns its path.
inline std::string WriteTemporary(const std::string& file_name, const std::string& text) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() /
                                          ("gearrattle-cli-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(directory);
  const std::filesystem::path path = directory / file_name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  return path.string();
}

inline ReferenceFile LoadText(const std::string& text, const std::string& file_name = "ref.json",
                              bool requests_allowed = false) {
  return LoadReferenceFile(WriteTemporary(file_name, text), requests_allowed);
}

}  // namespace gearrattle::cli::testing
