#include "experiments/episode_farm.h"

#include <signal.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>

#include "experiments/plan_problem.h"
#include "planners/parallel.h"

#ifdef MRSIM_WITH_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace mrsim::experiments {
namespace {

/// A failure of the MPI job itself (a rank that died, a broken link): a
/// runtime failure, exit 1.
class FarmError : public Error {
 public:
  explicit FarmError(const std::string& what) : Error(what, Kind::kRuntime) {}
};

}  // namespace

bool FarmHasMpi() {
#ifdef MRSIM_WITH_MPI
  return true;
#else
  return false;
#endif
}

nlohmann::json FarmStatsJson(const FarmStats& s) {
  return {{"calls", s.calls},
          {"items", s.items},
          {"local_items", s.local_items},
          {"bytes_sent", s.bytes_sent},
          {"bytes_received", s.bytes_received},
          {"compute_s", s.compute_s},
          {"communicate_s", s.communicate_s}};
}

#ifdef MRSIM_WITH_MPI
namespace {

MPI_Comm& Comm(void* p) { return *static_cast<MPI_Comm*>(p); }

// MRSIM_FARM_FAULT=RANK:CALL (tests, docs/mpi.md): rank RANK kills itself
// with SIGKILL when it starts Map call number CALL (0-based), as a crashed
// node would.
long FaultCall(int rank) {
  const char* env = std::getenv("MRSIM_FARM_FAULT");
  if (!env) return -1;
  char* end = nullptr;
  const long r = std::strtol(env, &end, 10);
  if (end == env || *end != ':') return -1;
  const char* c = end + 1;
  const long call = std::strtol(c, &end, 10);
  if (end == c || *end != '\0' || call < 0) return -1;
  return r == rank ? call : -1;
}

void Check(int rc, int rank, int ranks, long call, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw FarmError("MPI failure on rank " + std::to_string(rank) + " of " + std::to_string(ranks) + " in " + what +
                  " (farm call " + std::to_string(call) + "): " + std::string(text, static_cast<size_t>(len)) +
                  "; the run stops: the checkpoint of the output folder, if the command writes one, resumes it "
                  "with --resume");
}

int CountOf(std::uint64_t n, const std::string& what) {
  if (n > static_cast<std::uint64_t>(INT_MAX)) throw FarmError("MPI: " + what + " too large for one message");
  return static_cast<int>(n);
}

}  // namespace
#endif

EpisodeFarm::EpisodeFarm(bool mpi, int jobs) : mpi_(mpi), jobs_(jobs), uncaught_(std::uncaught_exceptions()) {
  if (jobs < 1) throw InputError("--jobs: expected at least 1");
  if (!mpi) return;
#ifdef MRSIM_WITH_MPI
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) throw InputError("--mpi: MPI is already initialised in this process");
  int provided = 0;
  // Only the main thread calls MPI; the worker threads never do.
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw FarmError("--mpi: MPI_Init_thread failed");
  comm_ = new MPI_Comm;
  MPI_Comm_dup(MPI_COMM_WORLD, &Comm(comm_));
  // Failures come back as return codes (turned into FarmError) instead of
  // ending the process inside the library.
  MPI_Comm_set_errhandler(Comm(comm_), MPI_ERRORS_RETURN);
  MPI_Comm_rank(Comm(comm_), &rank_);
  MPI_Comm_size(Comm(comm_), &ranks_);
  fault_call_ = FaultCall(rank_);
#else
  throw InputError("--mpi: this mrsim was built without MPI (install libopenmpi-dev and openmpi-bin, configure "
                   "again; docs/mpi.md)");
#endif
}

EpisodeFarm::~EpisodeFarm() {
#ifdef MRSIM_WITH_MPI
  if (!comm_) return;
  const bool unwinding = std::uncaught_exceptions() > uncaught_;
  if (unwinding && ranks_ > 1) return;  // the other ranks may wait for this one: no collective call
  MPI_Comm_free(&Comm(comm_));
  delete static_cast<MPI_Comm*>(comm_);
  MPI_Finalize();
#endif
}

std::vector<std::string> EpisodeFarm::Map(long n, const std::function<std::string(long, int)>& item) {
  const long call = stats_.calls++;
  stats_.items += n;
  if (call == fault_call_) raise(SIGKILL);
  // This rank's items: rank, rank + K, rank + 2K, ...
  const long mine = n > rank_ ? (n - rank_ + ranks_ - 1) / ranks_ : 0;
  std::vector<std::string> local(static_cast<size_t>(mine));
  const auto t0 = std::chrono::steady_clock::now();
  planners::ParallelFor(mine, jobs_, [&](long k, int worker) { local[k] = item(rank_ + k * ranks_, worker); });
  const auto t1 = std::chrono::steady_clock::now();
  stats_.compute_s += std::chrono::duration<double>(t1 - t0).count();
  stats_.local_items += mine;
  if (ranks_ == 1) return local;
#ifdef MRSIM_WITH_MPI
  MPI_Comm comm = Comm(comm_);
  // Lengths first (each rank's count is known to all), then the bytes.
  std::vector<std::uint64_t> lens(local.size());
  std::string bytes;
  for (size_t k = 0; k < local.size(); ++k) lens[k] = local[k].size(), bytes += local[k];
  std::vector<int> counts(ranks_), displs(ranks_);
  for (int r = 0, at = 0; r < ranks_; ++r) {
    counts[r] = CountOf(n > r ? static_cast<std::uint64_t>((n - r + ranks_ - 1) / ranks_) : 0, "item count");
    displs[r] = at;
    at += counts[r];
  }
  std::vector<std::uint64_t> all_lens(static_cast<size_t>(n));
  Check(MPI_Allgatherv(lens.data(), CountOf(lens.size(), "item count"), MPI_UINT64_T, all_lens.data(), counts.data(),
                       displs.data(), MPI_UINT64_T, comm),
        rank_, ranks_, call, "gathering result lengths");
  std::vector<int> byte_counts(ranks_), byte_displs(ranks_);
  std::uint64_t total = 0;
  for (int r = 0; r < ranks_; ++r) {
    std::uint64_t sum = 0;
    for (int k = 0; k < counts[r]; ++k) sum += all_lens[static_cast<size_t>(displs[r] + k)];
    byte_counts[r] = CountOf(sum, "results");
    byte_displs[r] = CountOf(total, "results");
    total += sum;
  }
  std::string all(total, '\0');
  Check(MPI_Allgatherv(bytes.data(), CountOf(bytes.size(), "results"), MPI_BYTE, all.data(), byte_counts.data(),
                       byte_displs.data(), MPI_BYTE, comm),
        rank_, ranks_, call, "gathering results");
  stats_.communicate_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  stats_.bytes_sent += bytes.size() + lens.size() * sizeof(std::uint64_t);
  stats_.bytes_received += total + static_cast<std::uint64_t>(n) * sizeof(std::uint64_t);
  // Item i is rank i mod K's (i / K)-th.
  std::vector<std::string> out(static_cast<size_t>(n));
  for (int r = 0; r < ranks_; ++r) {
    size_t at = static_cast<size_t>(byte_displs[r]);
    for (int k = 0; k < counts[r]; ++k) {
      const size_t len = all_lens[static_cast<size_t>(displs[r] + k)];
      out[static_cast<size_t>(r + static_cast<long>(k) * ranks_)] = all.substr(at, len);
      at += len;
    }
  }
  return out;
#else
  return local;
#endif
}

std::vector<double> EpisodeFarm::MapDoubles(long n, const std::function<double(long, int)>& item) {
  const std::vector<std::string> r = Map(n, [&](long i, int w) {
    FarmWriter out;
    out.Double(item(i, w));
    return out.bytes();
  });
  std::vector<double> out(r.size());
  for (size_t i = 0; i < r.size(); ++i) out[i] = FarmReader(r[i]).Double();
  return out;
}

std::string EpisodeFarm::Broadcast(const std::string& text) {
  if (ranks_ == 1) return text;
#ifdef MRSIM_WITH_MPI
  MPI_Comm comm = Comm(comm_);
  std::uint64_t len = root() ? text.size() : 0;
  Check(MPI_Bcast(&len, 1, MPI_UINT64_T, 0, comm), rank_, ranks_, stats_.calls, "broadcasting a length");
  std::string out = root() ? text : std::string(len, '\0');
  Check(MPI_Bcast(out.data(), CountOf(len, "broadcast"), MPI_BYTE, 0, comm), rank_, ranks_, stats_.calls,
        "broadcasting");
  return out;
#else
  return text;
#endif
}

}  // namespace mrsim::experiments
