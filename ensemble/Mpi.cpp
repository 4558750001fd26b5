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

int runMpiSession(const StudySpec&, const std::string&, const std::function<int(BatchRunner&)>&, int) {
  throw SceneError("--mpi: this riser was built without MPI (install libopenmpi-dev and rebuild)");
}

#else

bool mpiAvailable() { return true; }

namespace {

constexpr int kTagRequest = 1;  // worker -> manager: {finished index or -1, status}
constexpr int kTagTask = 2;     // manager -> worker: {index to run or -1 to stop, batch generation, points follow}
constexpr int kTagPoints = 3;   // manager -> worker: the batch's design points as JSON text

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

// Rank 0: hands out realizations batch by batch. A worker that asks while the batch has nothing
// left waits (its request is kept) until the next batch or the end.
class MpiManager final : public BatchRunner {
 public:
  explicit MpiManager(int workers) : workers_(workers), sent_generation_(static_cast<std::size_t>(workers) + 1, 0) {}
  int workers() const override { return workers_; }

  void run(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, const std::vector<DesignPoint>& points) override {
    ++generation_;
    std::string pointsText;
    if (!points.empty()) {
      nlohmann::json pj = nlohmann::json::array();
      for (const auto& p : points) pj.push_back({p.u, p.seeds});
      pointsText = pj.dump();
    }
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
                   todo.size(), states.size(), workers_, workers_ == 1 ? "" : "s");
    Progress progress(plan.spec.name, states.size(), done0, failed0, workers_, opt.quiet);
    std::size_t next = 0, running = 0;
    auto give = [&](int rank) {
      if (next >= todo.size()) return false;
      auto task = todo[next++];
      int msg[3] = {static_cast<int>(task), generation_, 0};
      const bool newBatch = sent_generation_[static_cast<std::size_t>(rank)] != generation_;
      msg[2] = newBatch && !pointsText.empty();
      MPI_Send(msg, 3, MPI_INT, rank, kTagTask, MPI_COMM_WORLD);
      if (msg[2])
        MPI_Send(pointsText.data(), static_cast<int>(pointsText.size()), MPI_CHAR, rank, kTagPoints, MPI_COMM_WORLD);
      sent_generation_[static_cast<std::size_t>(rank)] = generation_;
      states[task].status = Status::Running;
      ++running;
      progress.started(plan.realizations[task].id, running);
      return true;
    };
    std::vector<int> still;
    for (int rank : parked_)
      if (!give(rank)) still.push_back(rank);
    parked_ = still;
    while (running > 0 || next < todo.size()) {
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
      if (!give(st.MPI_SOURCE)) parked_.push_back(st.MPI_SOURCE);
    }
    progress.close();
    writeIndex(plan, dir, scanAll(plan, dir));
  }

  //! Tells every worker to stop, once each has asked for work (a worker's first request may still be on its way).
  void stop() {
    while (static_cast<int>(parked_.size()) < workers_) {
      int msg[2];
      MPI_Request req;
      MPI_Status st;
      MPI_Irecv(msg, 2, MPI_INT, MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &req);
      waitGently(req, &st);
      parked_.push_back(st.MPI_SOURCE);
    }
    int msg[3] = {-1, generation_, 0};
    for (int rank : parked_) MPI_Send(msg, 3, MPI_INT, rank, kTagTask, MPI_COMM_WORLD);
    parked_.clear();
  }

 private:
  int workers_, generation_ = 0;
  std::vector<int> parked_;
  std::vector<int> sent_generation_;  // per rank: the batch whose points it last received
};

// One rank: the batches run locally, one job each.
class LocalRunner final : public BatchRunner {
 public:
  int workers() const override { return 1; }
  void run(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, const std::vector<DesignPoint>&) override {
    PoolOptions o = opt;
    o.jobs = 1;
    runLocal(plan, dir, o, riserExecutable());
  }
};

// Any other rank: asks for work, runs it as a child process, asks again. A grid study's plan is
// the spec's; an adaptive batch's plan is rebuilt from the points that come with its first task.
int worker(const StudySpec& spec, const StudyDir& dir, const std::string& exe, int rank, int threads) {
  int msg[2] = {-1, 0};
  Plan plan;
  int generation = -1;
  for (;;) {
    MPI_Send(msg, 2, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
    int task[3] = {-1, 0, 0};
    MPI_Request req;
    MPI_Status st;
    MPI_Irecv(task, 3, MPI_INT, 0, kTagTask, MPI_COMM_WORLD, &req);
    waitGently(req, &st);
    if (task[0] < 0) return 0;
    if (task[2]) {
      MPI_Status ps;
      MPI_Probe(0, kTagPoints, MPI_COMM_WORLD, &ps);
      int n = 0;
      MPI_Get_count(&ps, MPI_CHAR, &n);
      std::string text(static_cast<std::size_t>(n), '\0');
      MPI_Recv(text.data(), n, MPI_CHAR, 0, kTagPoints, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::vector<DesignPoint> points;
      for (const auto& p : nlohmann::json::parse(text)) points.push_back({p[0].get<double>(), p[1].get<int>()});
      plan = expandAt(spec, points);
      generation = task[1];
    } else if (generation < 0) {
      plan = expand(spec);
      generation = task[1];
    }
    RealizationState rs;
    try {
      rs = runBlocking(plan, static_cast<std::size_t>(task[0]), dir, exe, nlohmann::json{{"mpi_rank", rank}}, threads);
    } catch (const std::exception& e) {
      // Could not even start (fork, disk): the manager records it as failed from the message.
      std::fprintf(stderr, "riser study (MPI worker): %s\n", e.what());
      rs.status = Status::Failed;
    }
    msg[0] = task[0];
    msg[1] = static_cast<int>(rs.status);
  }
}

}  // namespace

int runMpiSession(const StudySpec& spec, const std::string& results, const std::function<int(BatchRunner&)>& manager,
                  int threads) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int code = 0;
  try {
    StudyDir dir(results, spec.name);
    if (size == 1) {
      std::fprintf(stderr, "[%s] one MPI rank: running locally with 1 job\n", spec.name.c_str());
      LocalRunner local;
      code = manager(local);
    } else if (rank == 0) {
      MpiManager m(size - 1);
      try {
        code = manager(m);
      } catch (const SceneError&) {
        m.stop();
        throw;
      }
      m.stop();
    } else {
      code = worker(spec, dir, riserExecutable(), rank, threads);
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

int runMpi(const std::string& spec_path, const std::string& results, const PoolOptions& opt) {
  // A bad spec is found identically by every rank (the plan is deterministic): 2 everywhere.
  StudySpec spec;
  std::string bad;
  try {
    spec = loadSpec(spec_path);
    expand(spec);
  } catch (const SceneError& e) {
    bad = e.what();
  }
  if (!bad.empty()) {
    int provided = 0, rank = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) std::fprintf(stderr, "riser study: %s\n", bad.c_str());
    MPI_Finalize();
    return 2;
  }
  return runMpiSession(spec, results, [&](BatchRunner& runner) {
    Plan plan = expand(spec);
    StudyDir dir(results, plan.spec.name);
    runner.run(plan, dir, opt, {});
    auto states = scanAll(plan, dir);
    writeIndex(plan, dir, states);
    return summarize(plan, dir, states, opt.quiet, opt.next);
  }, opt.threads);
}

#endif

}  // namespace riser::ensemble
