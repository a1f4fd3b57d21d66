#pragma once
/// Campaigns across processes with MPI (build option FRAS_WITH_MPI, launched under mpirun):
/// rank r runs the seeds k with k mod size = r, and rank 0 gathers every episode's JSON line.
/// Without MPI (or outside mpirun) this is a single rank 0 of size 1.

#include <string>
#include <vector>

namespace fras::experiments {

class Distributed {
 public:
  /// Initialises MPI if this build has it (MPI_THREAD_FUNNELED: only this thread calls MPI).
  Distributed();
  ~Distributed();
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool enabled() const { return size_ > 1; }

  /// Gathers every rank's lines on rank 0 (rank order); other ranks get an empty vector.
  std::vector<std::string> gather(const std::vector<std::string>& lines) const;

  /// True when this binary was built with MPI support.
  static bool built_with_mpi();

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace fras::experiments
