#include "vloc/dataset/fuzz/sequence_folder.h"

#include "vloc/dataset/fuzz/fuzz_files.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/util/file.h"

namespace vloc::fuzz {

void FuzzSequenceFolder(const SequenceLayout& layout, const uint8_t* data, size_t size) {
  const std::string dir = WriteFuzzFiles(layout.target, layout.folder, layout.files, data, size);
  for (const auto& [file, bytes] : layout.fixed_files) {
    WriteSeedFile(dir, file, bytes);
  }
  (void)DetectSequenceFormat(dir);
  const Result<Sequence> sequence = OpenSequence(dir, layout.format);
  if (!sequence.ok()) return;
  (void)sequence->duration_s();
  (void)sequence->median_fps();
  (void)sequence->NumFramesWithReferencePose();
  if (sequence->size() > 0) {
    (void)sequence->frame_record(sequence->size() - 1);
    (void)sequence->ReferencePoseAt(0);
  }
}

}  // namespace vloc::fuzz
