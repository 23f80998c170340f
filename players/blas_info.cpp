#include "players/blas_info.h"

#include <dlfcn.h>

#include <climits>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <ATen/ops/mm.h>
#include <ATen/ops/ones.h>

namespace uavarena {
namespace {

std::string real_path(const char* path) {
  char buffer[PATH_MAX];
  if (path != nullptr && ::realpath(path, buffer) != nullptr) return buffer;
  return path != nullptr ? path : "";
}

std::string family_of(const std::string& path) {
  auto has = [&](const char* s) { return path.find(s) != std::string::npos; };
  if (has("openblas")) return "OpenBLAS";
  if (has("mkl")) return "MKL";
  if (has("blis")) return "BLIS";
  if (has("atlas")) return "ATLAS";
  if (has("/blas/libblas") || has("libblas")) return "reference BLAS (netlib; slow)";
  return "unknown BLAS";
}

std::set<std::string> mapped_blas_libraries() {
  std::set<std::string> found;
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    size_t slash = line.find('/');
    if (slash == std::string::npos) continue;
    std::string path = line.substr(slash);
    std::string file = path.substr(path.rfind('/') + 1);
    if (file.find("blas") != std::string::npos || file.find("mkl") != std::string::npos ||
        file.find("blis") != std::string::npos || file.find("atlas") != std::string::npos) {
      found.insert(path);
    }
  }
  return found;
}

}  // namespace

std::string loaded_blas() {
  // Make sure the BLAS path of LibTorch has run at least once.
  at::Tensor a = at::ones({64, 64});
  at::Tensor b = at::mm(a, a);
  (void)b;

  void* sgemm = ::dlsym(RTLD_DEFAULT, "sgemm_");
  Dl_info info{};
  if (sgemm != nullptr && ::dladdr(sgemm, &info) != 0 && info.dli_fname != nullptr) {
    std::string path = real_path(info.dli_fname);
    std::string name = family_of(path);
    if (name == "OpenBLAS") {
      using ConfigFn = char* (*)();
      if (auto config = reinterpret_cast<ConfigFn>(::dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
        name = config();
      }
    }
    return name + " (sgemm_ from " + path + ")";
  }
  std::set<std::string> mapped = mapped_blas_libraries();
  if (mapped.empty()) return "none found (no sgemm_ symbol, no BLAS library mapped)";
  std::ostringstream out;
  out << family_of(*mapped.begin()) << " (mapped:";
  for (const std::string& path : mapped) out << ' ' << path;
  out << ')';
  return out.str();
}

bool set_blas_threads(int threads) {
  using SetFn = void (*)(int);
  if (auto set = reinterpret_cast<SetFn>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set(threads);
    return true;
  }
  return false;
}

}  // namespace uavarena
