#include "vmpc/deploy/benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <ATen/Parallel.h>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/hash.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"

namespace vmpc::deploy {
namespace fs = std::filesystem;
namespace {

// one-draw files written before benchmark.planner_draws have no draw column
const std::string kHeaderNoDraw = "task_set,task,task_seed,cost,start_px,start_cm,final_px,final_cm,success,steps,plan_s,end";
const std::string kHeader = kHeaderNoDraw + ",draw";

std::string RowLine(const EpisodeRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%s,%d,%llu,%s,%.3f,%.3f,%.3f,%.3f,%d,%d,%.3f,%s,%d", r.task_set.c_str(), r.task,
                static_cast<unsigned long long>(r.task_seed), r.cost.c_str(), r.start_px, r.start_cm, r.final_px,
                r.final_cm, r.success ? 1 : 0, r.steps, r.plan_s, r.end.c_str(), r.draw);
  return buf;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

EpisodeRow ParseRow(const std::string& line, const std::string& path, int lineno, bool with_draw) {
  const auto f = Split(line);
  const size_t columns = with_draw ? 13 : 12;
  VMPC_CHECK(f.size() == columns, path, ":", lineno, ": expected ", columns, " columns (",
             with_draw ? kHeader : kHeaderNoDraw, "), got ", f.size());
  auto num = [&](int i) {
    char* end = nullptr;
    const double v = std::strtod(f[i].c_str(), &end);
    VMPC_CHECK(end && *end == '\0' && !f[i].empty(), path, ":", lineno, ": column ", i + 1, " ('", f[i],
               "') is not a number");
    return v;
  };
  EpisodeRow r;
  r.task_set = f[0];
  r.task = static_cast<int>(num(1));
  r.task_seed = std::strtoull(f[2].c_str(), nullptr, 10);
  r.cost = f[3];
  r.start_px = num(4);
  r.start_cm = num(5);
  r.final_px = num(6);
  r.final_cm = num(7);
  r.success = num(8) != 0;
  r.steps = static_cast<int>(num(9));
  r.plan_s = num(10);
  r.end = f[11];
  if (with_draw) {
    const double d = num(12);
    VMPC_CHECK(d >= 0 && d == std::floor(d), path, ":", lineno, ": column 13 (draw) must be a whole number >= 0, got ",
               f[12]);
    r.draw = static_cast<int>(d);
  }
  return r;
}

std::string Percent(int k, int n) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.0f %% (%d/%d)", n ? 100.0 * k / n : 0.0, k, n);
  return buf;
}

}  // namespace

std::uint64_t BenchmarkTaskSeed(std::uint64_t seed, const std::string& task_set, int index) {
  return DeriveSeed(seed, {Fnv1a64(task_set), static_cast<std::uint64_t>(index)});
}

std::uint64_t BenchmarkPlannerSeed(std::uint64_t task_seed, int draw) {
  // draw 0 keeps the seed of the benchmarks run before there were draws
  if (draw == 0) return DeriveSeed(task_seed, {0xe9});
  return DeriveSeed(task_seed, {0xe9, static_cast<std::uint64_t>(draw)});
}

void WriteEpisodesCsv(const std::string& path, const std::vector<EpisodeRow>& rows) {
  std::string text = kHeader + "\n";
  for (const auto& r : rows) text += RowLine(r) + "\n";
  WriteTextFile(path, text);
}

std::vector<EpisodeRow> ReadEpisodesCsv(const std::string& path) {
  VMPC_CHECK(fs::exists(path), "episodes file ", path, " does not exist (run `vmpc benchmark` first)");
  std::stringstream ss(ReadTextFile(path));
  std::string line;
  std::getline(ss, line);
  VMPC_CHECK(line == kHeader || line == kHeaderNoDraw, path, ":1: expected the header '", kHeader, "'");
  const bool with_draw = line == kHeader;
  std::vector<EpisodeRow> rows;
  for (int n = 2; std::getline(ss, line); ++n)
    if (!line.empty()) rows.push_back(ParseRow(line, path, n, with_draw));
  return rows;
}

std::string SummaryMarkdown(const std::vector<EpisodeRow>& rows, double success_px) {
  std::vector<std::string> sets, costs;
  int draws = 1;
  bool all_true = true;  // simulated rows know the true distance; a real robot's are marked by the operator
  for (const auto& r : rows) {
    if (std::find(sets.begin(), sets.end(), r.task_set) == sets.end()) sets.push_back(r.task_set);
    if (std::find(costs.begin(), costs.end(), r.cost) == costs.end()) costs.push_back(r.cost);
    all_true = all_true && r.final_cm >= 0;
    draws = std::max(draws, r.draw + 1);
  }
  std::ostringstream os;
  os << "Success rate (object's " << (all_true ? "true final distance" : "final distance (true in sim, marked by the operator on a real robot)")
     << " to the goal under " << success_px
     << " px at 48x64 in the first camera), per cost and task set; ";
  if (draws > 1)
    os << "(successes/episodes), " << draws << " planner draws per task.\n\n| cost |";
  else
    os << "(successes/tasks).\n\n| cost |";
  for (const auto& s : sets) os << " " << s << " |";
  os << " all | mean final distance (cm) | mean start distance (cm) |\n|---|";
  for (size_t i = 0; i < sets.size() + 3; ++i) os << "---:|";
  os << "\n";
  auto mean = [](double sum, int n) {
    if (n == 0) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof(b), "%.1f", sum / n);
    return std::string(b);
  };
  for (const auto& c : costs) {
    os << "| " << c << " |";
    int all_k = 0, all_n = 0, cm_n = 0;
    double cm = 0, start = 0;
    for (const auto& s : sets) {
      int k = 0, n = 0;
      for (const auto& r : rows)
        if (r.cost == c && r.task_set == s) {
          ++n;
          k += r.success;
          if (r.final_cm >= 0) {
            ++cm_n;
            cm += r.final_cm;
            start += r.start_cm;
          }
        }
      all_k += k;
      all_n += n;
      os << " " << Percent(k, n) << " |";
    }
    os << " " << Percent(all_k, all_n) << " | " << mean(cm, cm_n) << " | " << mean(start, cm_n) << " |\n";
  }
  return os.str();
}

BenchmarkReport RunBenchmark(const BenchmarkOptions& o) {
  VMPC_CHECK(o.tasks_per_set > 0, "benchmark.tasks_per_set must be > 0, got ", o.tasks_per_set);
  VMPC_CHECK(!o.task_sets.empty() && !o.costs.empty(), "benchmark: give at least one task set and one cost");
  VMPC_CHECK(o.workers >= 1, "benchmark.workers must be >= 1, got ", o.workers);
  VMPC_CHECK(o.planner_draws >= 1, "benchmark.planner_draws must be >= 1, got ", o.planner_draws);
  VMPC_CHECK(o.make_robot && o.load_models, "benchmark: make_robot and load_models must be set");
  for (const auto& s : o.task_sets) task::TaskSetByName(s, o.runner.episode.success_px);
  ParseCosts(o.costs);
  auto log = Logger("benchmark");
  MakeDirs(o.out_dir + "/episodes");

  struct Item {
    std::string set;
    int index;
    int draw;
  };
  std::vector<Item> items;
  for (const auto& s : o.task_sets)
    for (int i = 0; i < o.tasks_per_set; ++i)
      for (int d = 0; d < o.planner_draws; ++d) items.push_back({s, i, d});
  const size_t total = items.size() * o.costs.size();

  std::mutex mu;
  std::map<std::tuple<std::string, int, int, std::string>, EpisodeRow> done;
  BenchmarkReport report;
  std::atomic<size_t> next{0};
  std::atomic<int> finished{0};
  std::exception_ptr error;

  auto folder = [&](const Item& it, const std::string& cost) {
    char name[64];
    std::snprintf(name, sizeof(name), "%s_%02d", it.set.c_str(), it.index);
    return o.out_dir + "/episodes/" + name + "/" + cost + (it.draw > 0 ? "_draw" + std::to_string(it.draw) : "");
  };
  // finished episodes are read back, not re-run
  for (const auto& it : items)
    for (const auto& c : o.costs) {
      const std::string row = folder(it, c) + "/row.csv";
      if (!fs::exists(row)) continue;
      const auto rows = ReadEpisodesCsv(row);
      VMPC_CHECK(rows.size() == 1, row, ": expected one episode row");
      done[{it.set, it.index, it.draw, c}] = rows[0];
      ++report.reused;
    }
  if (report.reused > 0) log->info("resuming: {} of {} episodes already done", report.reused, total);

  const int workers = std::min<int>(o.workers, static_cast<int>(items.size()));
  const int threads_before = at::get_num_threads();
  if (workers > 1) at::set_num_threads(std::max(1, threads_before / workers));
  auto work = [&] {
    try {
      std::unique_ptr<robot::Robot> robot;
      Models models;
      for (size_t i; (i = next.fetch_add(1)) < items.size();) {
        const Item& it = items[i];
        std::vector<std::string> todo;
        {
          std::lock_guard<std::mutex> lock(mu);
          for (const auto& c : o.costs)
            if (!done.count({it.set, it.index, it.draw, c})) todo.push_back(c);
        }
        if (todo.empty()) continue;
        if (!robot) {
          robot = o.make_robot();
          models = o.load_models(*robot);
        }
        const std::uint64_t seed = BenchmarkTaskSeed(o.seed, it.set, it.index);
        const task::Task task = task::GenerateSimTask(*robot, seed, task::TaskSetByName(it.set, o.runner.episode.success_px));
        for (const auto& cost : todo) {
          if (o.stop && o.stop->load()) return;
          RunnerOptions ro = o.runner;
          ro.episode.seed = BenchmarkPlannerSeed(seed, it.draw);
          ro.episode.stop = o.stop;
          const std::string dir = folder(it, cost);
          const EpisodeResult r = RunTaskEpisode(*robot, models, ParseCost(cost), task, ro, dir);
          if (r.end == EpisodeEnd::kInterrupted) return;
          EpisodeRow row;
          row.task_set = it.set;
          row.task = it.index;
          row.task_seed = seed;
          row.cost = cost;
          const auto& g = task.cameras[0].goal_points[0];
          const auto& s0 = task.cameras[0].start_points[0];
          row.start_px = std::hypot(s0[0] - g[0], s0[1] - g[1]);
          row.start_cm = r.start_cm;
          row.final_px = r.final_px[0];
          row.final_cm = r.final_cm;
          row.success = r.success;
          row.steps = r.steps;
          row.plan_s = r.plan_seconds_mean;
          row.end = r.EndName();
          row.draw = it.draw;
          WriteEpisodesCsv(dir + "/row.csv", {row});
          std::lock_guard<std::mutex> lock(mu);
          done[{it.set, it.index, it.draw, cost}] = row;
          ++report.ran;
          const int n = ++finished + report.reused;
          log->info("[{}/{}] {} task {}{} ({:.0f} cm) with {}: {:.1f} px / {:.1f} cm at the end, {}", n, total, it.set,
                    it.index, o.planner_draws > 1 ? " draw " + std::to_string(it.draw) : std::string(), row.start_cm,
                    cost, row.final_px, row.final_cm, row.success ? "success" : "failure");
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      next = items.size();  // the others stop after their current task
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  at::set_num_threads(threads_before);
  if (error) std::rethrow_exception(error);

  for (const auto& it : items)
    for (const auto& c : o.costs) {
      auto f = done.find({it.set, it.index, it.draw, c});
      if (f != done.end()) report.rows.push_back(f->second);
    }
  report.interrupted = report.rows.size() < total;
  WriteEpisodesCsv(o.out_dir + "/episodes.csv", report.rows);
  WriteTextFile(o.out_dir + "/summary.md", SummaryMarkdown(report.rows, o.runner.episode.success_px));
  return report;
}

void CheckCostsForRealRobot(const std::vector<std::string>& costs) {
  for (const Cost c : ParseCosts(costs))
    VMPC_CHECK(!InfoOf(c).needs_truth, "--costs: ", InfoOf(c).name, " needs the simulator's true positions; leave it "
               "out on a real robot");
}

BenchmarkReport RunRealBenchmark(const BenchmarkOptions& o, const std::vector<std::string>& files,
                                 robot::Robot& robot, const Models& models, const BenchmarkOperator& op) {
  CheckCostsForRealRobot(o.costs);
  VMPC_CHECK(op.wait_for_scene && op.mark, "benchmark: a real robot's benchmark needs its operator's callbacks");
  auto log = Logger("benchmark");
  BenchmarkReport report;
  for (size_t i = 0; i < files.size(); ++i) {
    const task::Task base = task::ReadTask(files[i]);
    task::CheckTaskMatchesRobot(base, robot.camera_names(), robot.image_height(), robot.image_width(), files[i]);
    const std::string stem = fs::path(files[i]).stem().string();
    for (const std::string& cost : o.costs) {
      if (o.stop && o.stop->load()) {
        report.interrupted = true;
        break;
      }
      const std::string dir = o.out_dir + "/episodes/" + stem + "/" + cost;
      if (fs::exists(dir + "/row.csv")) {
        report.rows.push_back(ReadEpisodesCsv(dir + "/row.csv").at(0));
        ++report.reused;
        continue;
      }
      std::printf("\n=== task %s (%zu/%zu), cost %s: set up the start scene, then press Enter ", stem.c_str(), i + 1,
                  files.size(), cost.c_str());
      std::fflush(stdout);
      op.wait_for_scene();
      task::Task t = base;
      const robot::Observation first = robot.Observe();
      if (!t.has_start()) {
        const auto pts = op.mark(first, "the object to move (d_0)");
        for (size_t v = 0; v < pts.size(); ++v) t.cameras[v].start_points = {pts[v]};
      }
      MakeDirs(dir);
      const EpisodeResult r = RunTaskEpisode(robot, models, ParseCost(cost), t, o.runner, dir);
      if (r.end == EpisodeEnd::kInterrupted) {
        report.interrupted = true;
        break;
      }
      std::printf("episode ended (%s); the final frame is %s/frames/final.png\n", r.EndName().c_str(), dir.c_str());
      const auto final_pts = op.mark(robot.Observe(), "where the object is now");
      EpisodeRow row;
      row.task_set = "real";
      row.task = static_cast<int>(i);
      row.cost = cost;
      const task::Point& g = t.cameras[0].goal_points[0];
      row.start_px = std::hypot(t.cameras[0].start_points[0][0] - g[0], t.cameras[0].start_points[0][1] - g[1]);
      row.final_px = std::hypot(final_pts[0][0] - g[0], final_pts[0][1] - g[1]);
      row.start_cm = row.final_cm = -1;
      row.success = row.final_px < o.runner.episode.success_px;
      row.steps = r.steps;
      row.plan_s = r.plan_seconds_mean;
      row.end = r.EndName();
      WriteEpisodesCsv(dir + "/row.csv", {row});
      report.rows.push_back(row);
      ++report.ran;
      log->info("task {} cost {}: final distance {:.1f} px (operator), {}", stem, cost, row.final_px,
                row.success ? "success" : "failure");
    }
    if (report.interrupted) break;
  }
  WriteEpisodesCsv(o.out_dir + "/episodes.csv", report.rows);
  WriteTextFile(o.out_dir + "/summary.md", SummaryMarkdown(report.rows, o.runner.episode.success_px));
  return report;
}

}  // namespace vmpc::deploy
