#include "ensemble/Mpi.hpp"

#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>

#include "core/util/Errors.hpp"

#ifdef RISER_HAVE_MPI
#include <mpi.h>
#endif

namespace riser::ensemble {

#ifndef RISER_HAVE_MPI

bool mpiAvailable() { return false; }

int runMpi(const std::string&, const std::string&, const PoolOptions&) {
  throw SceneError("--mpi: this riser was built without MPI (install libopenmpi-dev and rebuild)");
}

#else

bool mpiAvailable() { return true; }

namespace {

constexpr int kTagRequest = 1;  // worker -> manager: {finished index or -1, status}
constexpr int kTagTask = 2;     // manager -> worker: index to run, or -1 to stop

// Waits for a non-blocking operation without spinning: Open MPI's blocking calls busy-poll, and
// an idle manager must not take a core from the workers on an oversubscribed node.
void waitGently(MPI_Request& req, MPI_Status* st, const std::function<void()>& idle = {}) {
  int flag = 0;
  for (;;) {
    MPI_Test(&req, &flag, st);
    if (flag) return;
    if (idle) idle();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int manager(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, int workers) {
  prepareDir(plan, dir);
  std::vector<RealizationState> states = scanAll(plan, dir);
  std::vector<std::size_t> todo = todoList(states, opt.retry_failed);
  std::size_t done0 = 0, failed0 = 0;
  for (auto& s : states) {
    if (s.status == Status::Done) ++done0;
    else if (s.status == Status::Failed && !opt.retry_failed) ++failed0;
  }
  writeIndex(plan, dir, states);
  if (!opt.quiet)
    std::fprintf(stderr, "[%s] running %zu of %zu realizations on %d MPI worker%s\n", plan.spec.name.c_str(),
                 todo.size(), states.size(), workers, workers == 1 ? "" : "s");
  Progress progress(plan.spec.name, states.size(), done0, failed0, workers, opt.quiet);

  std::size_t next = 0, running = 0;
  int active = workers;
  while (active > 0) {
    int msg[2];
    MPI_Request req;
    MPI_Status st;
    MPI_Irecv(msg, 2, MPI_INT, MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &req);
    waitGently(req, &st, [&] { progress.tick(running); });
    if (msg[0] >= 0) {
      auto i = static_cast<std::size_t>(msg[0]);
      --running;
      // The worker wrote the record; read it back (it carries the error text).
      states[i] = scanOne(plan, plan.realizations[i], dir);
      if (states[i].status != Status::Done && states[i].status != Status::Failed) {
        states[i].status = Status::Failed;
        states[i].error = "worker on rank " + std::to_string(st.MPI_SOURCE) + " reported " +
                          statusName(static_cast<Status>(msg[1])) + " but the record does not say so";
      }
      progress.finished(states[i], plan.realizations[i].id, running);
      writeIndex(plan, dir, states);
    }
    int task = -1;
    if (next < todo.size()) {
      task = static_cast<int>(todo[next++]);
      states[static_cast<std::size_t>(task)].status = Status::Running;
      ++running;
      progress.started(plan.realizations[static_cast<std::size_t>(task)].id, running);
    } else {
      --active;
    }
    MPI_Send(&task, 1, MPI_INT, st.MPI_SOURCE, kTagTask, MPI_COMM_WORLD);
  }
  progress.close();
  states = scanAll(plan, dir);
  writeIndex(plan, dir, states);
  return summarize(plan, dir, states, opt.quiet, opt.next);
}

int worker(const Plan& plan, const StudyDir& dir, const std::string& exe, int rank) {
  int msg[2] = {-1, 0};
  for (;;) {
    MPI_Send(msg, 2, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
    int task = -1;
    MPI_Request req;
    MPI_Status st;
    MPI_Irecv(&task, 1, MPI_INT, 0, kTagTask, MPI_COMM_WORLD, &req);
    waitGently(req, &st);
    if (task < 0) return 0;
    RealizationState rs;
    try {
      rs = runBlocking(plan, static_cast<std::size_t>(task), dir, exe, nlohmann::json{{"mpi_rank", rank}});
    } catch (const std::exception& e) {
      // Could not even start (fork, disk): the manager records it as failed from the message.
      std::fprintf(stderr, "riser study (MPI worker): %s\n", e.what());
      rs.status = Status::Failed;
    }
    msg[0] = task;
    msg[1] = static_cast<int>(rs.status);
  }
}

}  // namespace

int runMpi(const std::string& spec_path, const std::string& results, const PoolOptions& opt) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int code = 0;
  try {
    Plan plan = loadPlan(spec_path);
    StudyDir dir(results, plan.spec.name);
    std::string exe = riserExecutable();
    if (size == 1) {
      if (!opt.quiet) std::fprintf(stderr, "[%s] one MPI rank: running locally with 1 job\n", plan.spec.name.c_str());
      PoolOptions o = opt;
      o.jobs = 1;
      code = runLocal(plan, dir, o, exe);
    } else if (rank == 0) {
      code = manager(plan, dir, opt, size - 1);
    } else {
      code = worker(plan, dir, exe, rank);
    }
  } catch (const SceneError& e) {
    if (rank == 0) std::fprintf(stderr, "riser study: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "riser study (rank %d): %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return code;
}

#endif

}  // namespace riser::ensemble
