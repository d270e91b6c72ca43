// libFuzzer target for the --config YAML reader (config.h): any text must give a ConfigFile or a
// Status, and every typed read of every key a value or a recorded error, never a crash, UB or a
// hang. Each key is read as every type an options struct uses, then Finish reports the first
// error. scripts/fuzz.sh builds it and seeds it with the shipped configs (configs/*.yaml).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vloc/util/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vloc::Result<vloc::ConfigFile> config = vloc::ConfigFile::Parse(text, "fuzz.yaml");
  if (!config.ok()) return 0;
  vloc::ConfigSection top = config->Section("");
  for (const std::string& key : config->Keys()) {
    double number = 0.0;
    float single = 0.0f;
    int integer = 0;
    bool flag = false;
    size_t count = 0;
    unsigned small = 0;
    std::string word;
    std::vector<double> list;
    size_t choice = 0;
    top.Read(key, &number);
    top.Read(key, &single);
    top.Read(key, &integer);
    top.Read(key, &flag);
    top.Read(key, &count);
    top.Read(key, &small);
    top.Read(key, &word);
    top.Read(key, &list);
    top.ReadChoice(key, {"patch", "descriptor"}, &choice);
  }
  (void)config->Finish();
  return 0;
}
