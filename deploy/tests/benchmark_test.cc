#include "vmpc/deploy/benchmark.h"

#include <torch/torch.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "test_doubles.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/random.h"
#include "vmpc/sim/sim_robot.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::deploy {
namespace {

using vmpc::testing::ErrorOf;
using vmpc::testing::TempDir;

EpisodeRow Row(std::string set, int task, std::string cost, double px, double cm) {
  EpisodeRow r;
  r.task_set = set;
  r.task = task;
  r.cost = cost;
  r.final_px = px;
  r.final_cm = cm;
  r.start_cm = set == "long" ? 30 : 15;
  r.success = px < 15;
  r.steps = 120;
  r.end = "steps";
  return r;
}

// The [benchmark] keys through their field list.
TEST(Benchmark, TheOptionsRoundTripThroughTheirFieldList) {
  BenchmarkOptions o;
  o.task_sets = {"short"};
  o.tasks_per_set = 7;
  o.seed = 3;
  o.costs = {"oracle", "do-nothing"};
  o.workers = 2;
  o.planner_draws = 3;
  vmpc::testing::ExpectFieldListRoundTrip(o, "benchmark.costs", "benchmark.worker");
}

TEST(Benchmark, TaskSeedsDependOnlyOnSetAndIndex) {
  EXPECT_EQ(BenchmarkTaskSeed(0, "long", 3), BenchmarkTaskSeed(0, "long", 3));
  EXPECT_NE(BenchmarkTaskSeed(0, "long", 3), BenchmarkTaskSeed(0, "short", 3));
  EXPECT_NE(BenchmarkTaskSeed(0, "long", 3), BenchmarkTaskSeed(0, "long", 4));
  EXPECT_NE(BenchmarkTaskSeed(0, "long", 3), BenchmarkTaskSeed(1, "long", 3));
}

// Draw 0 keeps the planner seed of the benchmarks run before there were
// draws; the others differ from it and from each other.
TEST(Benchmark, PlannerSeedsDependOnTheTaskAndTheDraw) {
  const std::uint64_t task = BenchmarkTaskSeed(0, "short", 1);
  EXPECT_EQ(BenchmarkPlannerSeed(task, 0), DeriveSeed(task, {0xe9}));
  EXPECT_NE(BenchmarkPlannerSeed(task, 1), BenchmarkPlannerSeed(task, 0));
  EXPECT_NE(BenchmarkPlannerSeed(task, 2), BenchmarkPlannerSeed(task, 1));
  EXPECT_NE(BenchmarkPlannerSeed(task, 1), BenchmarkPlannerSeed(BenchmarkTaskSeed(0, "short", 2), 1));
}

TEST(Benchmark, SummaryCountsEpisodesWhenThereAreSeveralDraws) {
  EpisodeRow a = Row("short", 0, "oracle", 3, 2), b = Row("short", 0, "oracle", 20, 12);
  b.draw = 1;
  EXPECT_EQ(SummaryMarkdown({a, b}, 15),
            "Success rate (object's true final distance to the goal under 15 px at 48x64 in the first camera), per "
            "cost and task set; (successes/episodes), 2 planner draws per task.\n\n"
            "| cost | short | all | mean final distance (cm) | mean start distance (cm) |\n"
            "|---|---:|---:|---:|---:|\n"
            "| oracle | 50 % (1/2) | 50 % (1/2) | 7.0 | 15.0 |\n");
}

TEST(Benchmark, SummaryIsThePapersTable) {
  const std::vector<EpisodeRow> rows = {Row("long", 0, "registration", 5, 4),   Row("long", 1, "registration", 20, 12),
                                        Row("short", 0, "registration", 3, 2),  Row("long", 0, "propagation", 30, 25),
                                        Row("long", 1, "propagation", 25, 20),  Row("short", 0, "propagation", 14, 11)};
  EXPECT_EQ(SummaryMarkdown(rows, 15),
            "Success rate (object's true final distance to the goal under 15 px at 48x64 in the first camera), per "
            "cost and task set; (successes/tasks).\n\n"
            "| cost | long | short | all | mean final distance (cm) | mean start distance (cm) |\n"
            "|---|---:|---:|---:|---:|---:|\n"
            "| registration | 50 % (1/2) | 100 % (1/1) | 67 % (2/3) | 6.0 | 25.0 |\n"
            "| propagation | 0 % (0/2) | 100 % (1/1) | 33 % (1/3) | 18.7 | 25.0 |\n");
}

TEST(Benchmark, RealRobotRowsHaveNoCentimetres) {
  // a real robot's rows: distances marked by the operator in pixels, no cm
  EpisodeRow a = Row("real", 0, "registration", 6, -1), b = Row("real", 1, "registration", 30, -1);
  a.start_cm = b.start_cm = -1;
  EXPECT_EQ(SummaryMarkdown({a, b}, 15),
            "Success rate (object's final distance (true in sim, marked by the operator on a real robot) to the goal "
            "under 15 px at 48x64 in the first camera), per cost and task set; (successes/tasks).\n\n"
            "| cost | real | all | mean final distance (cm) | mean start distance (cm) |\n"
            "|---|---:|---:|---:|---:|\n"
            "| registration | 50 % (1/2) | 50 % (1/2) | - | - |\n");
}

TEST(Benchmark, EpisodesCsvRoundTripAndErrors) {
  TempDir dir;
  const std::string path = dir.path() + "/episodes.csv";
  WriteEpisodesCsv(path, {Row("long", 2, "oracle", 1.25, 0.5)});
  const auto rows = ReadEpisodesCsv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].cost, "oracle");
  EXPECT_EQ(rows[0].task, 2);
  EXPECT_DOUBLE_EQ(rows[0].final_px, 1.25);
  EXPECT_TRUE(rows[0].success);
  std::string text = ReadTextFile(path);
  text.replace(text.find("1.250"), 5, "abc");
  WriteTextFile(path, text);
  EXPECT_EQ(ErrorOf([&] { ReadEpisodesCsv(path); }), path + ":2: column 7 ('abc') is not a number");
  // the draw column round-trips; files written before it read as draw 0
  EpisodeRow d = Row("short", 1, "oracle", 2, 1);
  d.draw = 4;
  WriteEpisodesCsv(path, {d});
  EXPECT_EQ(ReadEpisodesCsv(path).at(0).draw, 4);
  WriteTextFile(path, "task_set,task,task_seed,cost,start_px,start_cm,final_px,final_cm,success,steps,plan_s,end\n"
                      "short,1,7,oracle,12.000,15.000,2.000,1.000,1,9,0.500,early_stop\n");
  const auto old = ReadEpisodesCsv(path);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].draw, 0);
  EXPECT_EQ(old[0].end, "early_stop");
  WriteTextFile(path, std::string("task_set,task,task_seed,cost,start_px,start_cm,final_px,final_cm,success,steps,") +
                          "plan_s,end,draw\nshort,1,7,oracle,12.000,15.000,2.000,1.000,1,9,0.500,steps,1.5\n");
  EXPECT_EQ(ErrorOf([&] { ReadEpisodesCsv(path); }),
            path + ":2: column 13 (draw) must be a whole number >= 0, got 1.5");
}

// A tiny benchmark with tiny models: all episodes run, a rerun re-runs none,
// a removed episode is run again, and the task seeds do not depend on workers.
TEST(Benchmark, ResumesWithoutRerunningFinishedEpisodes) {
  TempDir dir;
  testing::SaveTinyModels(dir.path());
  int robots = 0;
  BenchmarkOptions o;
  o.task_sets = {"short"};
  o.tasks_per_set = 2;
  o.costs = {"oracle", "tracker"};
  o.runner.episode.steps = 2;
  o.runner.episode.success_px = 5;  // the sim configs' threshold: tasks start at >= 10 px
  o.runner.episode.cem.samples = {20, 20};
  o.runner.episode.cem.elite_fraction = 0.1;
  o.runner.episode.write_frames = false;
  o.out_dir = dir.path() + "/bench";
  o.make_robot = [&] {
    ++robots;
    sim::SimRobotOptions so;
    so.start_near_object = 0;
    return sim::MakeSimRobot(so);
  };
  o.load_models = [&](robot::Robot& r) { return LoadModels(dir.path() + "/pred", "", torch::kCPU, r); };
  std::atomic<bool> stop{true};  // Ctrl-C before the first episode: nothing is run or kept
  o.stop = &stop;
  const BenchmarkReport stopped = RunBenchmark(o);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.ran, 0);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir + "/episodes/short_00/oracle/row.csv"));
  stop = false;
  const BenchmarkReport a = RunBenchmark(o);
  EXPECT_EQ(a.ran, 4);
  EXPECT_EQ(a.reused, 0);
  ASSERT_EQ(a.rows.size(), 4u);
  EXPECT_FALSE(a.interrupted);
  EXPECT_EQ(ReadEpisodesCsv(o.out_dir + "/episodes.csv").size(), 4u);
  EXPECT_NE(ReadTextFile(o.out_dir + "/summary.md").find("| oracle |"), std::string::npos);

  const int robots_before = robots;
  const BenchmarkReport b = RunBenchmark(o);
  EXPECT_EQ(b.ran, 0);
  EXPECT_EQ(b.reused, 4);
  EXPECT_EQ(robots, robots_before);  // nothing to run: no robot was even made
  std::filesystem::remove(o.out_dir + "/episodes/short_01/tracker/row.csv");
  const BenchmarkReport c = RunBenchmark(o);
  EXPECT_EQ(c.ran, 1);
  EXPECT_EQ(c.reused, 3);

  o.workers = 2;
  o.out_dir = dir.path() + "/bench2";
  o.costs = {"oracle"};
  const BenchmarkReport d = RunBenchmark(o);
  ASSERT_EQ(d.rows.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(d.rows[i].task_seed, a.rows[2 * i].task_seed);
    EXPECT_DOUBLE_EQ(d.rows[i].start_cm, a.rows[2 * i].start_cm);
    EXPECT_DOUBLE_EQ(d.rows[i].start_px, a.rows[2 * i].start_px);
  }
  // two planner draws: each task twice, draw 0 as the one-draw run, draw 1 in
  // its own folder with another planner seed
  o.planner_draws = 2;
  o.out_dir = dir.path() + "/bench3";
  o.tasks_per_set = 1;
  const BenchmarkReport e = RunBenchmark(o);
  ASSERT_EQ(e.rows.size(), 2u);
  EXPECT_EQ(e.rows[0].draw, 0);
  EXPECT_EQ(e.rows[1].draw, 1);
  EXPECT_EQ(e.rows[1].task_seed, e.rows[0].task_seed);
  EXPECT_DOUBLE_EQ(e.rows[0].final_px, d.rows[0].final_px);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/episodes/short_00/oracle_draw1/row.csv"));
  EXPECT_NE(ReadTextFile(o.out_dir + "/summary.md").find("2 planner draws per task"), std::string::npos);
  o.planner_draws = 0;
  EXPECT_EQ(ErrorOf([&] { RunBenchmark(o); }), "benchmark.planner_draws must be >= 1, got 0");
  o.planner_draws = 1;
  o.costs = {"sift"};
  EXPECT_EQ(ErrorOf([&] { RunBenchmark(o); }),
            "--cost 'sift' is not a cost; valid costs are: registration, propagation, tracker, oracle, do-nothing");
}

}  // namespace
}  // namespace vmpc::deploy
