#pragma once
// Flags and config keys shared by the trainers.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "vmpc/distributed/process_group.h"
#include "vmpc/training/predictor_trainer.h"
#include "vmpc/training/train_data.h"
#include "vmpc/training/train_loop.h"

namespace vmpc::app {

struct TrainFlags {
  CommonFlags common;
  std::vector<std::string> data;  ///< DIR or DIR:WEIGHT
  std::string out;
  std::optional<double> max_minutes;
  bool resume = false;
};

void AddTrainFlags(CLI::App* cmd, TrainFlags& flags, const std::string& default_config);
/// "DIR" or "DIR:WEIGHT" -> sources.  @throws vmpc::Error naming the flag.
std::vector<training::DataSource> ParseDataFlags(const std::vector<std::string>& data);
/// [train] loop keys (steps, log/eval/checkpoint intervals).
training::TrainLoopOptions ReadLoopOptions(ConfigReader& cfg, const TrainFlags& flags);
/// [distributed] keys (file_store, timeout_s, bucket_mb) under the launch
/// environment (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT).
distributed::DistributedOptions ReadDistributedOptions(ConfigReader& cfg);
/// Joins the process group when WORLD_SIZE > 1, writes the effective config
/// into the run folder (rank 0), runs the loop with SIGINT/SIGTERM as the
/// stop flag, prints "<name>: <out>: steps a -> b at r steps/s<summary()>"
/// and returns the exit code (1 diverged, 130 interrupted).  The run folder
/// records the scene of `data` (RecordDataScene).  `start`, if given, runs
/// once the run folder is locked and before the loop (one process only): it
/// may write the checkpoint the loop then resumes.
int RunTrainTask(training::TrainTask& task, training::TrainLoopOptions loop, const ConfigReader& cfg,
                 const std::vector<training::DataSource>& data, const distributed::DistributedOptions& dist,
                 const std::function<std::string()>& summary = {},
                 const std::function<void()>& start = {});

}  // namespace vmpc::app
