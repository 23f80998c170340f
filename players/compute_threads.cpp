#include "players/compute_threads.h"

#include <malloc.h>

#include <ATen/Parallel.h>

#include "players/blas_info.h"

namespace uavarena {

void use_one_compute_thread() {
  at::set_num_threads(1);
  set_blas_threads(1);
}

void keep_freed_memory() {
  // Setting either turns off glibc's dynamic thresholds. 32 MiB is glibc's largest mmap
  // threshold: blocks above it (the replay buffer) are still mapped on their own.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace uavarena
