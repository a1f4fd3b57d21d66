#include "experiments/distributed.hpp"

#ifdef FRAS_WITH_MPI
#include <mpi.h>
#endif

#include <numeric>

namespace fras::experiments {

#ifdef FRAS_WITH_MPI

Distributed::Distributed() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Distributed::~Distributed() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

std::vector<std::string> Distributed::gather(const std::vector<std::string>& lines) const {
  // One '\n'-joined buffer per rank, gathered with MPI_Gatherv.
  std::string local;
  for (const std::string& line : lines) local += line + '\n';
  int length = static_cast<int>(local.size());
  std::vector<int> lengths(static_cast<std::size_t>(size_));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(static_cast<std::size_t>(size_), 0);
  std::string all;
  if (rank_ == 0) {
    std::exclusive_scan(lengths.begin(), lengths.end(), offsets.begin(), 0);
    all.resize(static_cast<std::size_t>(offsets.back() + lengths.back()));
  }
  MPI_Gatherv(local.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0,
              MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (rank_ != 0) return out;
  std::size_t start = 0;
  for (std::size_t end = all.find('\n'); end != std::string::npos; end = all.find('\n', start)) {
    out.push_back(all.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

bool Distributed::built_with_mpi() {
  return true;
}

#else

Distributed::Distributed() = default;
Distributed::~Distributed() = default;
std::vector<std::string> Distributed::gather(const std::vector<std::string>& lines) const {
  return lines;
}
bool Distributed::built_with_mpi() {
  return false;
}

#endif

}  // namespace fras::experiments
