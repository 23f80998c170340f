// Which BLAS this process computes with. LibTorch calls the system BLAS for every Linear layer;
// Debian's reference BLAS is several times slower than OpenBLAS for the D3QN layer sizes, so
// benchmarks and `uavarena bench` print what is loaded.
#pragma once

#include <string>

namespace uavarena {

// Runs a small matrix product (so any lazily loaded back end is mapped), then names the
// library that provides sgemm_ in this process and its real path, e.g.
// "OpenBLAS 0.3.21 DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64
//  (sgemm_ from /usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3)".
// Falls back to the BLAS-like libraries listed in /proc/self/maps, or "none found".
std::string loaded_blas();

// Sets the BLAS library's own thread pool size where it has one (OpenBLAS); process-wide.
// Returns false when the loaded BLAS has no such control (reference BLAS is single-threaded).
bool set_blas_threads(int threads);

}  // namespace uavarena
