#include "train_config.h"

#include "sim_config.h"

#include "vmpc/config/fields.h"

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"

namespace vmpc::app {
void AddTrainFlags(CLI::App* cmd, TrainFlags& flags, const std::string& default_config) {
  AddCommonFlags(cmd, flags.common, default_config);
  cmd->add_option("--data", flags.data, "dataset directory, DIR or DIR:WEIGHT (repeatable: mixed by weight)")->required();
  cmd->add_option("--out", flags.out, "run folder (checkpoints, metrics.csv, images, the model)")->required();
  AddKeyFlag<std::int64_t>(cmd, flags.common, "--steps", "train.steps", "training steps");
  AddKeyFlag<std::string>(cmd, flags.common, "--device", "train.device", "cpu or cuda");
  cmd->add_flag("--resume", flags.resume, "continue the run in --out from its checkpoint");
  cmd->add_option("--max-minutes", flags.max_minutes,
                  "stop after this many minutes of wall clock, checkpointed and exported as at the last step "
                  "(exit 0); resume with --resume");
}

std::vector<training::DataSource> ParseDataFlags(const std::vector<std::string>& data) {
  std::vector<training::DataSource> out;
  for (const std::string& d : data) {
    training::DataSource s;
    const auto colon = d.rfind(':');
    s.dir = d;
    if (colon != std::string::npos) {
      char* end = nullptr;
      const double w = std::strtod(d.c_str() + colon + 1, &end);
      if (end && *end == '\0' && colon + 1 < d.size()) {
        VMPC_CHECK(w > 0, "--data ", d, ": the weight must be > 0");
        s.dir = d.substr(0, colon);
        s.weight = w;
      }
    }
    out.push_back(s);
  }
  return out;
}

training::TrainLoopOptions ReadLoopOptions(ConfigReader& cfg, const TrainFlags& flags) {
  training::TrainLoopOptions o;
  o.out_dir = flags.out;
  o.resume = flags.resume;
  ReadFields(cfg, o);
  if (flags.max_minutes) o.max_minutes = *flags.max_minutes;
  return o;
}

distributed::DistributedOptions ReadDistributedOptions(ConfigReader& cfg) {
  distributed::DistributedOptions o;
  ReadFields(cfg, o);
  return distributed::FromEnvironment(o);
}

int RunTrainTask(training::TrainTask& task, training::TrainLoopOptions loop, const ConfigReader& cfg,
                 const std::vector<training::DataSource>& data, const distributed::DistributedOptions& dist,
                 const std::function<std::string()>& summary,
                 const std::function<void()>& start) {
  std::unique_ptr<distributed::ProcessGroup> group;
  if (dist.enabled()) {
    group = distributed::ProcessGroup::Create(dist);
    task.SetDataParallel(group->rank(), group->world_size(), [&] { group->AllReduceGradients(task.model()); });
    loop.group = group.get();
  }
  const bool writer = group == nullptr || group->rank() == 0;
  std::optional<DirLock> lock;
  if (writer) {
    lock.emplace(loop.out_dir, task.name());
    RemoveStalePartials(loop.out_dir);  // a checkpoint's temporary left by a kill or a full disk
    WriteTextFile((std::filesystem::path(loop.out_dir) / "config.toml").string(), cfg.EffectiveToml());
    std::vector<std::string> dirs;
    for (const auto& d : data) dirs.push_back(d.dir);
    RecordDataScene(dirs, loop.out_dir);
  }
  if (start) {
    VMPC_CHECK(group == nullptr, "internal: a run's start step runs in one process");
    start();
  }
  const auto r = training::RunTraining(task, loop, StopFlag());
  std::cout << task.name() << ": " << loop.out_dir << ": steps " << r.first_step << " -> " << r.last_step << " at "
            << r.steps_per_second << " steps/s" << (r.timed_out ? " (--max-minutes spent)" : "");
  if (group) std::cout << " (rank " << group->rank() << " of " << group->world_size() << ")";
  std::cout << (summary && writer ? summary() : "") << "\n";
  if (r.diverged) return 1;
  return r.interrupted ? 130 : 0;
}

}  // namespace vmpc::app
