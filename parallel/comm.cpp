#include "parallel/comm.h"

#include "parallel/launcher.h"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include <time.h>

#ifdef UAVARENA_WITH_MPI
#include <mpi.h>
#endif

namespace uavarena::parallel {
namespace {

Comm& the_world() {
  static Comm comm;
  return comm;
}

#ifdef UAVARENA_WITH_MPI
bool g_initialised = false;

int checked_count(size_t n) {
  if (n > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("parallel: a message of " + std::to_string(n) +
                            " bytes exceeds MPI's int count");
  return static_cast<int>(n);
}

// MPI_ERRORS_ARE_FATAL is the default handler: a failed call ends the job with MPI's message.
bool active() {
  return g_initialised && world().size() > 1;
}

// Waits for a non-blocking operation without spinning a core: ranks often wait a long time
// (for the root's training, say), and on a machine with as many ranks as cores a blocking MPI
// call that busy-polls would slow the rank doing the work. Polls for ~1 ms, then sleeps 1 ms
// between tests (latency does not matter at the granularity of episodes and trainings).
void wait(MPI_Request& request) {
  int done = 0;
  for (int spin = 0; spin < 1000; ++spin) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
  }
  const timespec pause{0, 1000000};
  while (true) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    nanosleep(&pause, nullptr);
  }
}
#endif

}  // namespace

bool started_by_launcher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

bool built_with_mpi() {
#ifdef UAVARENA_WITH_MPI
  return true;
#else
  return false;
#endif
}

const Comm& world() {
  return the_world();
}

void Comm::broadcast(std::string& bytes, int root) const {
#ifdef UAVARENA_WITH_MPI
  if (!active()) return;
  unsigned long long n = bytes.size();
  MPI_Request r;
  MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD, &r);
  wait(r);
  bytes.resize(n);
  if (n) {
    MPI_Ibcast(bytes.data(), checked_count(n), MPI_BYTE, root, MPI_COMM_WORLD, &r);
    wait(r);
  }
#else
  (void)bytes;
  (void)root;
#endif
}

std::vector<std::string> Comm::gather(const std::string& mine, int root) const {
#ifdef UAVARENA_WITH_MPI
  if (active()) {
    const int n = checked_count(mine.size());
    std::vector<int> counts(rank_ == root ? size_ : 0), displs(counts.size());
    MPI_Request r;
    MPI_Igather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD, &r);
    wait(r);
    std::string all;
    if (rank_ == root) {
      size_t total = 0;
      for (int r = 0; r < size_; ++r) {
        displs[r] = checked_count(total);
        total += static_cast<size_t>(counts[r]);
      }
      checked_count(total);
      all.resize(total);
    }
    MPI_Igatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, root,
                 MPI_COMM_WORLD, &r);
    wait(r);
    std::vector<std::string> out;
    if (rank_ == root)
      for (int r = 0; r < size_; ++r) out.push_back(all.substr(displs[r], counts[r]));
    return out;
  }
#endif
  (void)root;
  return {mine};
}

void Comm::send(const std::string& bytes, int to, int tag) const {
#ifdef UAVARENA_WITH_MPI
  if (!active()) throw std::logic_error("parallel: send without other ranks");
  unsigned long long n = bytes.size();
  MPI_Request r;
  MPI_Isend(&n, 1, MPI_UNSIGNED_LONG_LONG, to, tag, MPI_COMM_WORLD, &r);
  wait(r);
  if (n) {
    MPI_Isend(bytes.data(), checked_count(n), MPI_BYTE, to, tag, MPI_COMM_WORLD, &r);
    wait(r);
  }
#else
  (void)bytes;
  (void)to;
  (void)tag;
  throw std::logic_error("parallel: send without MPI");
#endif
}

std::string Comm::receive(int from, int tag) const {
#ifdef UAVARENA_WITH_MPI
  if (!active()) throw std::logic_error("parallel: receive without other ranks");
  unsigned long long n = 0;
  MPI_Request r;
  MPI_Irecv(&n, 1, MPI_UNSIGNED_LONG_LONG, from, tag, MPI_COMM_WORLD, &r);
  wait(r);
  std::string bytes(n, '\0');
  if (n) {
    MPI_Irecv(bytes.data(), checked_count(n), MPI_BYTE, from, tag, MPI_COMM_WORLD, &r);
    wait(r);
  }
  return bytes;
#else
  (void)from;
  (void)tag;
  throw std::logic_error("parallel: receive without MPI");
#endif
}

void Comm::abort(const std::string& message, int code) const {
  if (message.empty()) {
  } else if (size_ > 1)
    std::fprintf(stderr, "uavarena: rank %d of %d: %s\n", rank_, size_, message.c_str());
  else
    std::fprintf(stderr, "uavarena: %s\n", message.c_str());
  std::fflush(stderr);
#ifdef UAVARENA_WITH_MPI
  if (g_initialised) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::_Exit(code);
}

void pack(std::string& blob, const std::string& field) {
  const unsigned long long n = field.size();
  blob.append(reinterpret_cast<const char*>(&n), sizeof n);
  blob += field;
}

std::string unpack(const std::string& blob, size_t& at) {
  unsigned long long n = 0;
  if (at + sizeof n > blob.size()) throw std::runtime_error("parallel: truncated blob");
  std::memcpy(&n, blob.data() + at, sizeof n);
  at += sizeof n;
  if (n > blob.size() - at) throw std::runtime_error("parallel: truncated blob");
  std::string out = blob.substr(at, n);
  at += n;
  return out;
}

void test_exit_point(const char* point) {
  static const char* spec = std::getenv("UAVARENA_TEST_EXIT");
  if (!spec || !*spec) return;
  static int calls = 0;
  const std::string text = spec;
  const size_t a = text.find(':'), b = text.rfind(':');
  if (a == std::string::npos || b == a) return;
  if (std::atoi(text.substr(0, a).c_str()) != world().rank()) return;
  if (text.substr(a + 1, b - a - 1) != point) return;
  if (++calls != std::atoi(text.substr(b + 1).c_str())) return;
  std::fprintf(stderr, "uavarena: rank %d: UAVARENA_TEST_EXIT: exiting at %s (call %d)\n",
               world().rank(), point, calls);
  std::fflush(stderr);
  std::_Exit(3);
}

Session::Session(int& argc, char**& argv) {
#ifdef UAVARENA_WITH_MPI
  // Started without a launcher (no mpirun): one process, without initialising MPI at all, so
  // a plain run neither pays for nor depends on MPI's runtime (a singleton init would work
  // too, but starts a helper daemon).
  if (!started_by_launcher()) return;
  int provided = 0;
  // Only the main thread calls MPI (the arena's thread pool and LibTorch never do).
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_initialised = true;
  Comm& w = the_world();
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef UAVARENA_WITH_MPI
  if (g_initialised) {
    MPI_Finalize();
    g_initialised = false;
  }
#endif
}

}  // namespace uavarena::parallel
