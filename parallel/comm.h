// Scale-out over MPI: the one small interface through which the binary's commands share work
// between processes (`mpirun -n P uavarena COMMAND ...`). No MPI header leaks out of this
// layer; without MPI (UAVARENA_WITH_MPI off) the same interface runs as one process of size 1.
//
// The model (docs/scaling.md): every rank parses the same argv and validates it identically;
// work is dealt statically by episode index, cell index or training seed (never by who is
// faster), each rank computes its share, and the root (rank 0) gathers the results, runs the
// same summary and serialisation code as a single process and writes every file. Non-root
// ranks write no output and print nothing but errors (main sends their stdout to /dev/null).
//
// Errors: a failure on any rank must not leave the others waiting in a collective call, so
// with more than one rank, main turns every exception that leaves a command into abort(),
// which prints the message and ends the whole job (MPI_Abort; mpirun then exits non-zero).
//
// Every call below except rank(), size(), is_root() and abort() is collective: every rank
// of the communicator must make it, in the same order. Blobs are raw bytes: the ranks must
// run the same binary on the same architecture (gathered records are copied as they are).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace uavarena::parallel {

// True when this binary was built with MPI.
bool built_with_mpi();

class Comm {
 public:
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  // `bytes` of `root` to every rank (resized on the others).
  void broadcast(std::string& bytes, int root = 0) const;

  // Every rank's `mine`, in rank order, on `root`; empty on the other ranks.
  std::vector<std::string> gather(const std::string& mine, int root = 0) const;

  // Point to point (not collective): `bytes` to rank `to`, and its receipt at `to`.
  void send(const std::string& bytes, int to, int tag) const;
  std::string receive(int from, int tag) const;

  // Prints "uavarena: rank R of P: MESSAGE" on stderr and ends every rank of the job with
  // exit code `code` (MPI_Abort); an empty message prints nothing. Without MPI or with one
  // rank: exits this process.
  [[noreturn]] void abort(const std::string& message, int code = 1) const;

  // Records of trivially copyable T (the same binary on every rank): every rank's records
  // concatenated in rank order on `root`, nothing on the others.
  template <typename T>
  std::vector<T> gather_records(const std::vector<T>& mine, int root = 0) const {
    static_assert(std::is_trivially_copyable_v<T>, "records are copied as bytes");
    std::string bytes(reinterpret_cast<const char*>(mine.data()), mine.size() * sizeof(T));
    std::vector<T> out;
    for (const std::string& b : gather(bytes, root)) {
      const size_t n = b.size() / sizeof(T), at = out.size();
      out.resize(at + n);
      if (n) std::memcpy(static_cast<void*>(out.data() + at), b.data(), n * sizeof(T));
    }
    return out;
  }

 private:
  friend class Session;
  friend const Comm& world();
  int rank_ = 0;
  int size_ = 1;
};

// The communicator of every process of the job (size 1 before Session or without MPI).
const Comm& world();

// MPI_Init in the constructor when built with MPI and started by a launcher (mpirun, mpiexec,
// srun: their environment variables say so), MPI_Finalize in the destructor. A binary started
// without one runs as one process and does not initialise MPI. One per process, in main.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

// Length-prefixed strings in one blob (for broadcast / gather / send of structured data).
void pack(std::string& blob, const std::string& field);
// The next field of `blob` at `at` (advanced past it); throws std::runtime_error when the
// blob is truncated.
std::string unpack(const std::string& blob, size_t& at);

// Test hook for a rank that dies during work: with UAVARENA_TEST_EXIT="R:POINT:N" in the
// environment, rank R ends itself (std::_Exit(3), no MPI_Finalize, as a crashed or killed
// process would) the N-th time it reaches `point`. Points: "eval" (before gathering a shared
// evaluation), "league-train" (before a training of a league), "league-cell" (before a
// rank's episodes of a league's payoff cell are gathered), "tune-eval" (before a rank's
// trainings of a tuning evaluation), "exploit-train" (before the root trains a best
// response). No effect without the variable.
void test_exit_point(const char* point);

}  // namespace uavarena::parallel
