#include "players/compute_threads.h"

#include <ATen/Parallel.h>

#include "players/blas_info.h"

namespace uavarena {

void use_one_compute_thread() {
  at::set_num_threads(1);
  set_blas_threads(1);
}

}  // namespace uavarena
