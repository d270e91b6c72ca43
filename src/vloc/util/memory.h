#pragma once

// The process's memory, for the stats of long runs (a soak must show its resident memory level
// off once the local windows are full).

namespace vloc {

// Resident set size of this process in MiB (Linux /proc/self/statm); -1 when it cannot be read.
double ResidentMemoryMb();

}  // namespace vloc
