#pragma once
/// @file
/// The episode farm: "evaluate these N independent work items and give me
/// their results in item order". Items run on `jobs` threads of this process
/// and, with MPI (`--mpi` under `mpirun`), across the ranks of the job: item
/// i goes to rank i mod K, each rank runs its items on its own threads, and
/// every rank receives every result (MPI_Allgatherv), in item order. An item
/// must compute its result from (seed, item index) alone, never from the
/// rank, the thread or the order of execution; then the results, and whatever
/// the command reduces from them in item order, are the same bytes on one
/// rank or many, with any thread count (docs/mpi.md).
///
/// Every rank runs the command's whole control flow (the optimiser, the
/// training loop), so that all of them reach the same farm calls with the
/// same items; only the root (rank 0) writes outputs and checkpoints, and
/// state that only the root has read (a checkpoint file) reaches the others
/// through Broadcast.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mrsim::experiments {

/// What a farm has sent and received, for the scaling report (docs/mpi.md).
struct FarmStats {
  long calls = 0;                  ///< Map calls
  long items = 0;                  ///< items of all Map calls (every rank's)
  long local_items = 0;            ///< items this rank ran
  std::uint64_t bytes_sent = 0;    ///< result bytes (and their lengths) this rank contributed
  std::uint64_t bytes_received = 0;  ///< result bytes (and lengths) this rank received from all ranks
  double compute_s = 0;      ///< wall time this rank spent running its items
  double communicate_s = 0;  ///< wall time in MPI calls (includes waiting for slower ranks)
};

class EpisodeFarm {
 public:
  /// `mpi`: join the MPI job (MPI_Init; one rank when not started by mpirun).
  /// `jobs`: threads per rank, >= 1. Throws InputError when `mpi` is asked
  /// of a build without MPI, or when MPI is already initialised.
  EpisodeFarm(bool mpi, int jobs);
  /// Finalises MPI, except while an exception unwinds on a job of several
  /// ranks: then the process ends without it and mpirun stops the other
  /// ranks (they may be waiting in a collective call this rank never reaches).
  ~EpisodeFarm();
  EpisodeFarm(const EpisodeFarm&) = delete;
  EpisodeFarm& operator=(const EpisodeFarm&) = delete;

  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  int jobs() const { return jobs_; }
  bool mpi() const { return mpi_; }
  /// Rank 0: the one that writes outputs, checkpoints and progress.
  bool root() const { return rank_ == 0; }

  /// Runs item(i, worker) for i = 0..n-1 (this rank's share, on its `jobs`
  /// threads, worker in 0..jobs-1 for per-thread scratch) and returns every
  /// item's bytes in item order, on every rank. An exception of an item is
  /// rethrown (the lowest failing item of this rank) before any
  /// communication; the other ranks then stop (see the destructor). Throws
  /// FarmError when MPI reports a failure (e.g. a rank that died).
  std::vector<std::string> Map(long n, const std::function<std::string(long item, int worker)>& item);
  /// Map for items whose result is one double (bit-exact).
  std::vector<double> MapDoubles(long n, const std::function<double(long item, int worker)>& item);
  /// The root's `text` on every rank (the others' argument is ignored).
  std::string Broadcast(const std::string& text);

  const FarmStats& stats() const { return stats_; }

 private:
  bool mpi_ = false;
  int rank_ = 0, ranks_ = 1, jobs_ = 1;
  int uncaught_ = 0;
  long fault_call_ = -1;  // test hook: this rank dies at the start of Map call number fault_call_
  void* comm_ = nullptr;  // MPI_Comm (a duplicate of MPI_COMM_WORLD, errors returned)
  FarmStats stats_;
};

/// The stats as JSON (calls, items, local_items, bytes_sent, bytes_received).
nlohmann::json FarmStatsJson(const FarmStats& s);

/// A farm item's result as bytes: values appended in order, bit for bit
/// (host byte order: the ranks of one job share it)...
class FarmWriter {
 public:
  void Double(double x) { Raw(&x, sizeof x); }
  void Int(std::int64_t x) { Raw(&x, sizeof x); }
  void Doubles(const double* x, std::size_t n) {
    Int(static_cast<std::int64_t>(n));
    Raw(x, n * sizeof(double));
  }
  void Text(const std::string& t) {
    Int(static_cast<std::int64_t>(t.size()));
    bytes_ += t;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void Raw(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

/// ... and read back in the same order. Throws std::runtime_error past the end.
class FarmReader {
 public:
  explicit FarmReader(const std::string& bytes) : bytes_(bytes) {}
  double Double() { return Get<double>(); }
  std::int64_t Int() { return Get<std::int64_t>(); }
  std::vector<double> Doubles() {
    std::vector<double> v(Count(sizeof(double)));
    for (double& x : v) x = Double();
    return v;
  }
  std::string Text() {
    const std::size_t n = Count(1);
    std::string t = bytes_.substr(at_, n);
    at_ += n;
    return t;
  }

 private:
  template <class T>
  T Get() {
    Need(sizeof(T));
    T x;
    std::memcpy(&x, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return x;
  }
  std::size_t Count(std::size_t each) {
    const std::int64_t n = Int();
    if (n < 0) throw std::runtime_error("farm result: negative length");
    Need(static_cast<std::size_t>(n) * each);
    return static_cast<std::size_t>(n);
  }
  void Need(std::size_t n) const {
    if (bytes_.size() - at_ < n) throw std::runtime_error("farm result: shorter than its contents");
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

/// Whether this build has the MPI backend.
bool FarmHasMpi();

}  // namespace mrsim::experiments
