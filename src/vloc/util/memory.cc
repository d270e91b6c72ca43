#include "vloc/util/memory.h"

#include <unistd.h>

#include <cstdio>

namespace vloc {

double ResidentMemoryMb() {
  std::FILE* file = std::fopen("/proc/self/statm", "r");
  if (file == nullptr) return -1.0;
  unsigned long long total_pages = 0, resident_pages = 0;
  const int read = std::fscanf(file, "%llu %llu", &total_pages, &resident_pages);
  std::fclose(file);
  const long page_bytes = sysconf(_SC_PAGESIZE);
  if (read != 2 || page_bytes <= 0) return -1.0;
  return static_cast<double>(resident_pages) * static_cast<double>(page_bytes) / (1024.0 * 1024.0);
}

}  // namespace vloc
