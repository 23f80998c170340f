// The process's compute threads outside the arena's own pool: LibTorch's intra-op pool and the
// BLAS library's. A D3QNLearner sets both to one (players/d3qn.h); a process that only acts
// (evaluation) keeps LibTorch's default (one thread per core) unless told otherwise. Each MPI
// rank runs with one, so that P ranks on P cores do not run P x cores spinning threads.
#pragma once

namespace uavarena {

// One intra-op thread for LibTorch and one BLAS thread; process-wide.
void use_one_compute_thread();

// Keeps freed heap memory in the process for the next allocation instead of handing it back
// to the kernel. LibTorch allocates and frees the same few hundred-kilobyte tensors on every
// gradient step; with glibc's defaults each of them was a fresh mmap or a trimmed heap top,
// and the page faults took half the update time. Process-wide, idempotent; the results are
// unchanged (only where memory comes from).
void keep_freed_memory();

}  // namespace uavarena
