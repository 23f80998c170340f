// The process's compute threads outside the arena's own pool: LibTorch's intra-op pool and the
// BLAS library's. A D3QNLearner sets both to one (players/d3qn.h); a process that only acts
// (evaluation) keeps LibTorch's default (one thread per core) unless told otherwise. Each MPI
// rank runs with one, so that P ranks on P cores do not run P x cores spinning threads.
#pragma once

namespace uavarena {

// One intra-op thread for LibTorch and one BLAS thread; process-wide.
void use_one_compute_thread();

}  // namespace uavarena
