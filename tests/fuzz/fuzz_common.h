// Shared by the libFuzzer targets: each input is written to a file (the readers take paths)
// and read; an exception is a correct answer to bad input, anything else a bug.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace facet::fuzz {

// Writes the input to `path` (returned).
inline std::string writeInput(const std::string& path, const uint8_t* data, size_t size) {
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

// A per-process scratch file with the given extension holding the input.
inline std::string inputFile(const uint8_t* data, size_t size, const std::string& ext) {
  return writeInput("/tmp/facet_fuzz_" + std::to_string(getpid()) + ext, data, size);
}

}  // namespace facet::fuzz
