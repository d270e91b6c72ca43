#pragma once

// The body shared by the libFuzzer targets of the sequence readers (fuzz-only code): the input's
// parts become the files of one layout (fuzz_files.h), the folder is opened with OpenSequence in
// that layout's format, and an opened sequence is queried the way commands query it, without
// decoding any image. Any input must give a Sequence or a Status, never a crash, a hang or a
// huge allocation.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vloc/dataset/sequence.h"

namespace vloc::fuzz {

struct SequenceLayout {
  std::string target;  // names the scratch folder, e.g. "tum"
  std::string folder;  // the sequence folder inside it (some readers read its name)
  SequenceFormat format = SequenceFormat::kAuto;
  std::vector<std::string> files;  // part i of the input -> files[i], relative to the folder
  // Files written with fixed bytes after the parts (e.g. a first image a reader decodes).
  std::vector<std::pair<std::string, std::string>> fixed_files;
};

void FuzzSequenceFolder(const SequenceLayout& layout, const uint8_t* data, size_t size);

}  // namespace vloc::fuzz
