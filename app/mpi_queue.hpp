// The ensemble's dynamic queue across MPI ranks (`mpirun -n K flowarrest ensemble SWEEP.toml`):
// rank 0 holds the queue and a dispatcher thread that hands the next index to whichever rank
// asks, while its own workers run runs too. Every rank writes into the same directory on a shared
// file system; the per-run claims (run/ensemble.hpp) guard the runs as they do between processes.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "run/ensemble.hpp"

namespace flowarrest::app {

// Whether this process was started by an MPI launcher (mpirun, srun with PMIx).
bool launched_by_mpi();

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);  // MPI_Init_thread
  ~MpiSession();                        // MPI_Finalize
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
};

class MpiQueue : public WorkQueue {
 public:
  // Collective: every rank constructs it with the same size. stop_requested: once true, the queue
  // hands out nothing more.
  MpiQueue(const MpiSession& session, std::size_t size, std::function<bool()> stop_requested);
  ~MpiQueue() override;
  std::optional<std::size_t> next() override;
  // Collective: a rank's last word to the queue (it asks no more); rank 0 waits until every rank
  // has said it, then stops its dispatcher.
  void finish();

 private:
  void dispatch();
  const MpiSession& session_;
  StridedQueue local_;
  std::function<bool()> stop_;
  std::mutex mutex_;  // one MPI call at a time on the asking ranks
  bool exhausted_ = false;
  bool finished_ = false;
  std::thread dispatcher_;
};

}  // namespace flowarrest::app
