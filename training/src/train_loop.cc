#include "vmpc/training/train_loop.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "vmpc/core/error.h"
#include "vmpc/distributed/process_group.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/core/text.h"

namespace vmpc::training {
namespace fs = std::filesystem;

torch::Device ParseDevice(const std::string& name) {
  VMPC_CHECK(name == "cpu" || name.rfind("cuda", 0) == 0, "--device '", name, "' is not a device; valid values are: cpu, cuda, cuda:N");
  if (name != "cpu")
    VMPC_CHECK(torch::cuda::is_available(), "--device ", name,
               ": this LibTorch has no CUDA (Debian's libtorch-dev is CPU-only); build against a CUDA LibTorch "
               "(CMAKE_PREFIX_PATH) or use --device cpu");
  return torch::Device(name);
}

double TeacherForcingProbability(std::int64_t step, double k) {
  if (k <= 0) return 0.0;
  return k / (k + std::exp(static_cast<double>(step) / k));
}

double StepDecay(double base, const std::vector<std::int64_t>& at, double factor, std::int64_t step) {
  double lr = base;
  for (const std::int64_t s : at)
    if (step >= s) lr *= factor;
  return lr;
}

void CheckStepDecay(const std::vector<std::int64_t>& at, double factor) {
  VMPC_CHECK(factor > 0 && factor <= 1, "train.lr_decay_factor must be in (0, 1], got ", factor);
  for (size_t i = 0; i < at.size(); ++i)
    VMPC_CHECK(at[i] > 0 && (i == 0 || at[i] > at[i - 1]), "train.lr_decay_steps must be increasing steps > 0, got ",
               at[i], " at position ", i);
}

void CheckMaxGradNorm(double max_grad_norm) {
  VMPC_CHECK(std::isfinite(max_grad_norm) && max_grad_norm >= 0,
             "train.max_grad_norm must be >= 0 (0 = no clipping), got ", max_grad_norm);
}

void SetAdamLearningRate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

namespace {

std::string CheckpointPath(const std::string& dir) { return (fs::path(dir) / "checkpoint.pt").string(); }
std::string MetricsPath(const std::string& dir) { return (fs::path(dir) / "metrics.csv").string(); }

}  // namespace

void SaveCheckpoint(TrainTask& task, const std::string& dir, std::int64_t steps_done) {
  torch::serialize::OutputArchive archive, model, optim;
  task.model().save(model);
  task.optimizer().save(optim);
  archive.write("model", model);
  archive.write("optimizer", optim);
  for (auto& [name, m] : task.extra_modules()) {
    torch::serialize::OutputArchive a;
    m->save(a);
    archive.write("extra_module_" + name, a);
  }
  for (auto& [name, o] : task.extra_optimizers()) {
    torch::serialize::OutputArchive a;
    o->save(a);
    archive.write("extra_optimizer_" + name, a);
  }
  archive.write("steps_done", torch::tensor(steps_done, torch::kLong));
  // serialised in memory, then written with checked writes: a full disk is a
  // clear error and the previous checkpoint stays (LibTorch's own file writer
  // aborted the process from a destructor)
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteTextFile(CheckpointPath(dir), bytes.str());
}

std::int64_t CheckpointSteps(const std::string& dir) {
  VMPC_CHECK(fs::exists(CheckpointPath(dir)), dir, ": no checkpoint.pt (a training run's folder holds one)");
  torch::serialize::InputArchive archive;
  torch::Tensor steps;
  try {
    archive.load_from(CheckpointPath(dir));
    archive.read("steps_done", steps);
  } catch (const c10::Error& e) {
    Fail(CheckpointPath(dir), ": not a training checkpoint (", e.what_without_backtrace(), ")");
  }
  return steps.item<std::int64_t>();
}

namespace {

std::int64_t LoadCheckpoint(TrainTask& task, const std::string& dir) {
  torch::serialize::InputArchive archive, model, optim;
  // LibTorch's load replaces a parameter of another shape without a word:
  // the shapes are compared here, before the first step would fail on them
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  for (const auto& p : task.model().named_parameters()) shapes.emplace_back(p.key(), p.value().sizes().vec());
  try {
    archive.load_from(CheckpointPath(dir));
    archive.read("model", model);
    archive.read("optimizer", optim);
    task.model().load(model);
    const auto loaded = task.model().named_parameters();
    for (const auto& [name, shape] : shapes) {
      const auto now = loaded[name].sizes().vec();
      VMPC_CHECK(now == shape, CheckpointPath(dir), ": cannot resume: its ", name, " is ", ListString(now),
                 ", the configured model's ", ListString(shape), "; resume with the settings the run was trained with "
                 "(its config.toml)");
    }
    task.optimizer().load(optim);
    for (auto& [name, m] : task.extra_modules()) {
      torch::serialize::InputArchive a;
      archive.read("extra_module_" + name, a);
      m->load(a);
    }
    for (auto& [name, o] : task.extra_optimizers()) {
      torch::serialize::InputArchive a;
      archive.read("extra_optimizer_" + name, a);
      o->load(a);
    }
    torch::Tensor steps;
    archive.read("steps_done", steps);
    return steps.item<std::int64_t>();
  } catch (const c10::Error& e) {
    Fail(CheckpointPath(dir), ": cannot resume from this checkpoint (", e.what_without_backtrace(),
         "); was it written with other model settings?");
  }
}

// Keeps the metrics of steps up to `steps_done`: a resumed run continues the
// same curve without the rows written after the checkpoint it resumes from.
void TrimMetrics(const std::string& dir, std::int64_t steps_done) {
  const std::string path = MetricsPath(dir);
  if (!fs::exists(path)) return;
  std::ifstream in(path);
  std::ostringstream kept;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      kept << line << "\n";
      header = false;
      continue;
    }
    if (std::stoll(line.substr(0, line.find(','))) <= steps_done) kept << line << "\n";
  }
  WriteTextFile(path, kept.str());
}

// A trainer that waits longer than this share of a logging interval is told once.
constexpr double kLoaderWaitWarning = 0.1;

class MetricsWriter {
 public:
  explicit MetricsWriter(const std::string& dir) : path_(MetricsPath(dir)) {
    if (!fs::exists(path_)) WriteTextFile(path_, "step,split,metric,value\n");
    out_.open(path_, std::ios::app);
    VMPC_CHECK(out_.good(), "cannot append to ", path_);
  }
  void Write(std::int64_t step, const char* split, const Metrics& m) {
    out_.precision(8);
    for (const auto& [name, value] : m) out_ << step << ',' << split << ',' << name << ',' << value << '\n';
    out_.flush();
  }

 private:
  std::string path_;
  std::ofstream out_;
};

std::string Describe(const Metrics& m) {
  std::ostringstream os;
  os.precision(4);
  for (size_t i = 0; i < m.size(); ++i) os << (i ? "  " : "") << m[i].first << " " << m[i].second;
  return os.str();
}

}  // namespace

namespace {

// A validation figure that is not a number is said loudly, never averaged in silently.
void WarnNonFinite(spdlog::logger& log, std::int64_t step, const Metrics& v) {
  std::string bad;
  for (const auto& [name, value] : v)
    if (!std::isfinite(value)) bad += (bad.empty() ? "" : ", ") + name;
  if (!bad.empty())
    log.warn("validation at step {}: not finite: {} (no validation sample for them, or the model diverged)", step, bad);
}

}  // namespace

std::optional<double> TrainTask::GuardedStep(const at::Tensor& loss, torch::optim::Optimizer& optimizer,
                                             double max_grad_norm) {
  optimizer.zero_grad();
  const bool finite_loss = std::isfinite(loss.item<double>());
  if (finite_loss) loss.backward();
  for (auto& group : optimizer.param_groups())
    for (auto& p : group.params()) {
      if (!finite_loss || !p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    }
  AfterBackward();
  // one reduction per parameter, no copies; not finite where any gradient is not
  double squares = 0;
  for (auto& group : optimizer.param_groups())
    for (auto& p : group.params()) {
      const double n = p.grad().norm().item<double>();
      squares += n * n;
    }
  const double norm = std::sqrt(squares);
  if (!finite_loss || !std::isfinite(norm)) return std::nullopt;
  if (max_grad_norm > 0 && norm > max_grad_norm)
    for (auto& group : optimizer.param_groups())
      for (auto& p : group.params()) p.mutable_grad().mul_(max_grad_norm / norm);
  optimizer.step();
  return norm;
}

TrainResult RunTraining(TrainTask& task, const TrainLoopOptions& o, const std::atomic<bool>* stop) {
  VMPC_CHECK(o.steps >= 0 && o.log_every >= 1 && o.eval_every >= 1 && o.checkpoint_every >= 1,
             "train.steps must be >= 0 and train.log_every, train.eval_every and train.checkpoint_every >= 1, got ",
             o.steps, ", ", o.log_every, ", ", o.eval_every, " and ", o.checkpoint_every);
  VMPC_CHECK(std::isfinite(o.max_minutes) && o.max_minutes >= 0 && o.max_minutes <= 60 * 24 * 366,
             "--max-minutes must be in [0, 527040] (0 = no limit), got ", o.max_minutes);
  auto log = Logger(task.name());
  distributed::ProcessGroup* group = o.group;
  const bool writer = group == nullptr || group->rank() == 0;  // only rank 0 writes
  MakeDirs(o.out_dir);
  TrainResult result;
  const bool has_checkpoint = fs::exists(CheckpointPath(o.out_dir));
  if (o.resume) {
    VMPC_CHECK(has_checkpoint, o.out_dir, ": --resume given but there is no checkpoint.pt to resume from");
    task.Resume(o.out_dir);
    result.first_step = LoadCheckpoint(task, o.out_dir);
    if (writer) TrimMetrics(o.out_dir, result.first_step);
    log->info("resuming {} from step {}", o.out_dir, result.first_step);
  } else {
    VMPC_CHECK(!has_checkpoint, o.out_dir, " already holds a training run (checkpoint.pt); pass --resume to continue it, "
                                           "or choose a new --out");
    if (writer && fs::exists(MetricsPath(o.out_dir))) fs::remove(MetricsPath(o.out_dir));
  }
  if (group != nullptr) {
    group->Barrier();  // every rank has read the checkpoint before rank 0 writes
    group->BroadcastParameters(task.model());
  }
  std::optional<MetricsWriter> metrics;
  if (writer) metrics.emplace(o.out_dir);
  result.last_step = result.first_step;

  const auto start = std::chrono::steady_clock::now();
  auto last_log = start;
  std::int64_t steps_at_last_log = result.first_step;
  double wait_at_last_log = task.loader_wait_seconds();
  bool warned_wait = false;
  double grad_norm_max = -1;  // the largest "grad_norm" a step reported since the last logged row; < 0: none
  for (std::int64_t step = result.first_step; step < o.steps; ++step) {
    bool stop_now = stop && stop->load();
    bool out_of_time =
        o.max_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= 60.0 * o.max_minutes;
    if (group != nullptr) {
      stop_now = group->AnyTrue(stop_now);
      out_of_time = group->AnyTrue(out_of_time);
    }
    if (stop_now) {
      result.interrupted = true;
      break;
    }
    if (out_of_time) {
      result.timed_out = true;
      log->info("step {}: --max-minutes {} spent; checkpointing and stopping", step, o.max_minutes);
      break;
    }
    task.model().train();
    const Metrics m = task.TrainStep(step);
    VMPC_CHECK(!m.empty(), "training task returned no loss");
    bool bad = !std::isfinite(m.front().second);
    if (group != nullptr) bad = group->AnyTrue(bad);
    if (bad) {
      log->error("step {}: the loss or a gradient is not finite (loss {}) — stopping before it is applied; the last "
                 "good checkpoint ({}) is kept. Lower the learning rate or check the data.",
                 step, m.front().second, CheckpointPath(o.out_dir));
      result.diverged = true;
      return result;
    }
    result.last_step = step + 1;
    for (const auto& [name, value] : m)
      if (name == "grad_norm") grad_norm_max = std::max(grad_norm_max, value);
    if (result.last_step % o.log_every == 0 || result.last_step == o.steps) {
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - last_log).count();
      const double rate = dt > 0 ? (result.last_step - steps_at_last_log) / dt : 0;
      // the share of the interval the steps spent waiting for their batches
      const double wait = task.loader_wait_seconds();
      const double wait_share = dt > 0 ? std::clamp((wait - wait_at_last_log) / dt, 0.0, 1.0) : 0.0;
      wait_at_last_log = wait;
      Metrics row = m;
      row.emplace_back("steps_per_s", rate);
      row.emplace_back("loader_wait_share", wait_share);
      // a logged row holds one step's figures: the window's largest gradient shows a spike between rows
      if (grad_norm_max >= 0) row.emplace_back("grad_norm_max", grad_norm_max);
      grad_norm_max = -1;
      if (writer) metrics->Write(result.last_step, "train", row);
      if (writer && wait_share > kLoaderWaitWarning && !warned_wait) {
        log->warn("steps {}-{}: the trainer waited {:.0f} % of the time for its data loader; more readers "
                  "(train.loader_threads) or a faster disk would speed it up (loader_wait_share in metrics.csv)",
                  steps_at_last_log, result.last_step, 100 * wait_share);
        warned_wait = true;
      }
      if (o.show_progress && writer) {
        // minutes:seconds, held under 10^12 s so that any step count prints as a number
        const auto eta = static_cast<long long>(
            std::min(rate > 0 ? static_cast<double>(o.steps - result.last_step) / rate : 0.0, 1e12));
        log->info("step {}/{}  {}  {:.2f} steps/s  ETA {}:{:02d}", result.last_step, o.steps, Describe(m), rate,
                  eta / 60, static_cast<int>(eta % 60));
      }
      last_log = now;
      steps_at_last_log = result.last_step;
    }
    if (!writer) continue;
    if (result.last_step % o.checkpoint_every == 0) SaveCheckpoint(task, o.out_dir, result.last_step);
    if (result.last_step % o.eval_every == 0 && result.last_step < o.steps) {
      torch::NoGradGuard g;
      task.model().eval();
      const Metrics v = task.Evaluate(result.last_step, o.out_dir);
      metrics->Write(result.last_step, "val", v);
      log->info("validation at step {}: {}", result.last_step, Describe(v));
      WarnNonFinite(*log, result.last_step, v);
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.steps_per_second = secs > 0 ? (result.last_step - result.first_step) / secs : 0;
  if (group != nullptr)
    log->info("rank {} of {}: {:.1f} s in collectives", group->rank(), group->world_size(),
              group->communication_seconds());
  if (!writer) return result;
  // at exit (done or Ctrl-C): checkpoint, a last evaluation, the deployable files
  SaveCheckpoint(task, o.out_dir, result.last_step);
  {
    torch::NoGradGuard g;
    task.model().eval();
    const Metrics v = task.Evaluate(result.last_step, o.out_dir);
    metrics->Write(result.last_step, "val", v);
    log->info("validation at step {}: {}", result.last_step, Describe(v));
    WarnNonFinite(*log, result.last_step, v);
  }
  task.Export(o.out_dir);
  return result;
}

}  // namespace vmpc::training
