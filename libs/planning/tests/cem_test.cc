#include "vmpc/planning/cem.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>

#include "vmpc/core/error.h"
#include "vmpc/robot/workspace.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::planning {
namespace {

// Σ_i w_i (x_i − c_i)²: a shifted, unevenly scaled bowl.
class Bowl : public CostFunction {
 public:
  Bowl(Eigen::VectorXd centre, Eigen::VectorXd weight) : c_(std::move(centre)), w_(std::move(weight)) {}
  void Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::VectorXd> costs) override {
    ++calls;
    for (int r = 0; r < x.rows(); ++r) costs[r] = (w_.array() * (x.row(r).transpose() - c_).array().square()).sum();
  }
  int calls = 0;

 private:
  Eigen::VectorXd c_, w_;
};

// The planner's defaults in the simulator's action space (the robot's workspace, as an episode sets it).
CemOptions Defaults() {
  CemOptions o;
  const robot::Workspace ws;
  o.action_low.assign(ws.action_low.begin(), ws.action_low.end());
  o.action_high.assign(ws.action_high.begin(), ws.action_high.end());
  return o;
}

CemOptions OneD() {
  CemOptions o;
  o.macro_actions = 1;
  o.action_dim = 1;
  o.initial_std = {1.0};
  o.action_low = {-5};
  o.action_high = {5};
  return o;
}

TEST(Cem, FindsTheMinimumOfAQuadratic) {
  CemPlanner cem(OneD());
  Bowl cost(Eigen::VectorXd::Constant(1, 1.7), Eigen::VectorXd::Ones(1));
  const CemResult r = cem.Plan(cost);
  EXPECT_NEAR(r.best[0], 1.7, 0.05);
  EXPECT_EQ(cost.calls, 3);  // one population per iteration
  EXPECT_LE(r.iteration_best.back(), r.iteration_best.front());
}

const double kStd[4] = {0.035, 0.035, 0.08, 0.17453292519943295};  // the default initial std

Eigen::VectorXd Centre20() {
  // about one initial std from the start, alternating signs, inside the bounds
  Eigen::VectorXd c(20);
  for (int i = 0; i < 20; ++i) c[i] = (i % 2 ? 0.9 : -0.8) * kStd[i % 4];
  return c;
}

TEST(Cem, Solves20DShiftedBowlWithThePapersSettings) {
  for (bool full : {false, true}) {
    CemOptions o = Defaults();  // 5 × 4, 400/200/200 samples, 5 % elites
    o.full_covariance = full;
    o.samples = {400, 200, 200, 200, 200, 200};  // a replan warm-started twice
    CemPlanner cem(o);
    Eigen::VectorXd w(20);
    for (int i = 0; i < 20; ++i) w[i] = 1.0 / (kStd[i % 4] * kStd[i % 4]);  // each variable in units of its std
    Bowl cost(Centre20(), w);
    const CemResult r = cem.Plan(cost);
    if (!full)
      for (int i = 0; i < 20; ++i) EXPECT_NEAR(r.best[i], Centre20()[i], 0.35 * kStd[i % 4]) << "var " << i;
    // 10 elites span at most 9 of 20 dimensions: with the ridge the full
    // covariance still descends, but more slowly (why diagonal is the default)
    EXPECT_LT(r.best_cost, (full ? 0.3 : 0.1) * r.iteration_best.front()) << "full " << full;
  }
}

TEST(Cem, RespectsTheActionBounds) {
  CemOptions o = OneD();
  o.action_low = {-1};
  o.action_high = {1};
  for (bool redraw : {false, true}) {
    o.redraw_out_of_bounds = redraw;
    CemPlanner cem(o);
    Bowl cost(Eigen::VectorXd::Constant(1, 3.0), Eigen::VectorXd::Ones(1));  // the minimum lies outside
    const CemResult r = cem.Plan(cost);
    EXPECT_LE(r.best[0], 1.0);
    EXPECT_NEAR(r.best[0], 1.0, 0.05);
  }
}

TEST(Cem, WarmStartShiftsTheMeanAndKeepsTheLastStepsVariance) {
  CemOptions o = Defaults();
  CemPlanner cem(o);
  Bowl cost(Centre20(), Eigen::VectorXd::Constant(20, 10.0));
  cem.Plan(cost);
  const Eigen::VectorXd mean = cem.mean(), sd = cem.stddev();
  cem.ShiftWarmStart();
  for (int i = 0; i < 16; ++i) {
    EXPECT_DOUBLE_EQ(cem.mean()[i], mean[i + 4]);
    EXPECT_NEAR(cem.stddev()[i], 0.2 * sd[i + 4], 1e-12);
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(cem.mean()[16 + k], 0.0);
    EXPECT_DOUBLE_EQ(cem.stddev()[16 + k], o.initial_std[k]);
  }
}

TEST(Cem, ResetStdPutsTheInitialStdBackAtEveryWarmStart) {
  CemOptions o = Defaults();
  o.reset_std = true;
  CemPlanner cem(o);
  Bowl cost(Centre20(), Eigen::VectorXd::Constant(20, 10.0));
  cem.Plan(cost);
  EXPECT_LT(cem.stddev()[0], 0.9 * o.initial_std[0]) << "the refit shrinks it";
  const Eigen::VectorXd mean = cem.mean();
  cem.ShiftWarmStart();
  for (int i = 0; i < 20; ++i) EXPECT_DOUBLE_EQ(cem.stddev()[i], o.initial_std[i % 4]);
  EXPECT_DOUBLE_EQ(cem.mean()[0], mean[4]);  // the mean shifts as without it
  cem.Plan(cost);
  cem.ShiftWarmStartByStep();
  for (int i = 0; i < 20; ++i) EXPECT_DOUBLE_EQ(cem.stddev()[i], o.initial_std[i % 4]);
}

TEST(Cem, PerStepWarmStartRegroupsByAveraging) {
  CemOptions o = Defaults();
  o.macro_actions = 2;
  o.action_dim = 1;
  o.repeat = 3;
  o.initial_std = {1.0};
  o.action_low = {-10};
  o.action_high = {10};
  CemPlanner cem(o);
  Bowl cost((Eigen::VectorXd(2) << 3.0, 6.0).finished(), Eigen::VectorXd::Ones(2));
  o.samples = {400, 200, 200, 200, 200};
  CemPlanner sharp(o);
  sharp.Plan(cost);
  const Eigen::VectorXd m = sharp.mean();  // ≈ (3, 6)
  sharp.ShiftWarmStartByStep();
  // steps 3 3 3 6 6 6 -> shifted 3 3 6 6 6 0 -> blocks (3+3+6)/3, (6+6+0)/3
  EXPECT_NEAR(sharp.mean()[0], (2 * m[0] + m[1]) / 3, 1e-12);
  EXPECT_NEAR(sharp.mean()[1], 2 * m[1] / 3, 1e-12);
  EXPECT_DOUBLE_EQ(sharp.stddev()[1], 1.0);
}

TEST(Cem, SameSeedSamePlan) {
  CemPlanner a(Defaults()), b(Defaults());
  Bowl c1(Centre20(), Eigen::VectorXd::Ones(20)), c2(Centre20(), Eigen::VectorXd::Ones(20));
  EXPECT_EQ(a.Plan(c1).best, b.Plan(c2).best);
}

// Records every population it scores.
class Recorder : public CostFunction {
 public:
  explicit Recorder(CostFunction& inner) : inner_(inner) {}
  void Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::VectorXd> costs) override {
    populations.push_back(x);
    inner_.Evaluate(x, costs);
    scores.push_back(costs);
  }
  std::vector<Eigen::MatrixXd> populations;
  std::vector<Eigen::VectorXd> scores;

 private:
  CostFunction& inner_;
};

// best cost, best[0], best[19] of the planner before iCEM's options, 17 digits
constexpr const char* kDefaultPlan = "0.21221566143006354 -0.040078748933596829 0.14317036462109611";

TEST(Cem, TheDefaultsPlanAsBefore) {
  // CEM without iCEM's options, pinned to the digits of the planner before
  // they existed: the same draws, the same plan
  CemPlanner cem(Defaults());
  Bowl cost(Centre20(), Eigen::VectorXd::Constant(20, 10.0));
  const CemResult r = cem.Plan(cost);
  EXPECT_EQ(StrCat(std::setprecision(17), r.best_cost, " ", r.best[0], " ", r.best[19]), kDefaultPlan);
}

TEST(Cem, ColoredNoiseHasTheSpectrumAskedFor) {
  const int n = 3000, T = 64;
  for (const double beta : {0.0, 1.0, 2.5}) {
    Rng rng(5);
    const Eigen::MatrixXd z = ColoredNoise(n, T, beta, rng);
    EXPECT_NEAR(z.array().square().mean(), 1.0, 0.1) << "unit variance, beta " << beta;
    // the mean periodogram at k = 1..T/2-1, and its slope against log k
    std::vector<double> lk, lp;
    const double pi = std::acos(-1.0);
    for (int k = 1; k < T / 2; ++k) {
      double power = 0;
      for (int r = 0; r < n; ++r) {
        double re = 0, im = 0;
        for (int t = 0; t < T; ++t) {
          re += z(r, t) * std::cos(2 * pi * k * t / T);
          im -= z(r, t) * std::sin(2 * pi * k * t / T);
        }
        power += re * re + im * im;
      }
      lk.push_back(std::log(k));
      lp.push_back(std::log(power / n));
    }
    const double mk = std::accumulate(lk.begin(), lk.end(), 0.0) / lk.size();
    const double mp = std::accumulate(lp.begin(), lp.end(), 0.0) / lp.size();
    double sxy = 0, sxx = 0;
    for (size_t i = 0; i < lk.size(); ++i) {
      sxy += (lk[i] - mk) * (lp[i] - mp);
      sxx += (lk[i] - mk) * (lk[i] - mk);
    }
    EXPECT_NEAR(sxy / sxx, -beta, 0.1) << "power ~ 1/f^beta";
  }
  // over the planner's 5 macro-actions: neighbours of beta 2.5 noise move
  // together (expected correlation 0.40 from the 5-point spectrum), white
  // noise's do not
  for (const double beta : {0.0, 2.5}) {
    Rng rng(6);
    const Eigen::MatrixXd z = ColoredNoise(4000, 5, beta, rng);
    const double lag1 = (z.leftCols(4).array() * z.rightCols(4).array()).mean();
    EXPECT_NEAR(lag1, beta == 0 ? 0.0 : 0.40, 0.04) << "beta " << beta;
  }
}

TEST(Cem, ColoredNoiseStillSolvesThe20DBowl) {
  CemOptions o = Defaults();
  o.noise_beta = 2.5;
  o.samples = {400, 200, 200, 200, 200, 200};
  CemPlanner cem(o);
  Eigen::VectorXd w(20);
  for (int i = 0; i < 20; ++i) w[i] = 1.0 / (kStd[i % 4] * kStd[i % 4]);
  Bowl cost(Centre20(), w);
  const CemResult r = cem.Plan(cost);
  EXPECT_LT(r.best_cost, 0.1 * r.iteration_best.front());
}

TEST(Cem, KeptElitesAreScoredAgainInTheNextPopulation) {
  CemOptions o = Defaults();
  o.samples = {100, 80, 64};
  o.elite_fraction = 0.1;
  o.keep_elites = 0.3;
  o.sample_mean = true;
  CemPlanner cem(o);
  Bowl bowl(Centre20(), Eigen::VectorXd::Constant(20, 10.0));
  Recorder cost(bowl);
  const CemResult r = cem.Plan(cost);
  ASSERT_EQ(cost.populations.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(cost.populations[i].rows(), o.samples[i]) << "the budget is the list's";
  for (size_t i = 0; i + 1 < 3; ++i) {
    // the best of iteration i opens iteration i + 1, with a fresh score
    Eigen::Index best;
    cost.scores[i].minCoeff(&best);
    EXPECT_EQ(cost.populations[i + 1].row(0), cost.populations[i].row(best)) << "iteration " << i + 1;
    EXPECT_LE(r.iteration_best[i + 1], r.iteration_best[i]) << "a kept best is never lost";
  }
  // ceil(0.3 · 8) = 3 elites kept, then the mean, in the last iteration
  EXPECT_EQ(cem.kept_elites().rows(), 3);
  // the kept elites, shifted, open the next replan, re-scored by its cost
  const Eigen::MatrixXd kept = cem.kept_elites();
  cem.ShiftWarmStart();
  Bowl moved(-Centre20(), Eigen::VectorXd::Constant(20, 10.0));
  Recorder next(moved);
  cem.Plan(next);
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(next.populations[0].row(e).head(16), kept.row(e).tail(16)) << "elite " << e;
    EXPECT_TRUE(next.populations[0].row(e).tail(4).isZero());
    Eigen::VectorXd fresh(1);
    moved.Evaluate(next.populations[0].row(e), fresh);
    EXPECT_DOUBLE_EQ(next.scores[0][e], fresh[0]) << "scored by the new cost, not the old";
  }
  // per real step: shifted as the mean is
  CemPlanner by_step(o);
  by_step.Plan(cost);
  const Eigen::MatrixXd before = by_step.kept_elites();
  by_step.ShiftWarmStartByStep();
  const Eigen::MatrixXd steps = by_step.Expand(before.row(0).transpose());
  EXPECT_NEAR(by_step.kept_elites()(0, 0), (2 * steps(1, 0) + steps(3, 0)) / 3, 1e-12);
}

TEST(Cem, TheMeanIsSampledInTheLastIteration) {
  CemOptions o = OneD();
  o.samples = {50, 40};
  o.sample_mean = true;
  CemPlanner cem(o);
  Bowl bowl(Eigen::VectorXd::Constant(1, 1.7), Eigen::VectorXd::Ones(1));
  Recorder cost(bowl);
  cem.Plan(cost);
  // the last iteration's first row is the mean that the first iteration's elites left
  double m = 0;
  std::vector<int> order(50);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return cost.scores[0][a] < cost.scores[0][b]; });
  for (int e = 0; e < 3; ++e) m += cost.populations[0](order[e], 0);  // ceil(0.05 · 50) = 3 elites
  EXPECT_NEAR(cost.populations[1](0, 0), m / 3, 1e-12);
}

TEST(Cem, BadOptionsAreClearErrors) {
  CemOptions o = Defaults();
  o.elite_fraction = 0.001;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem.elite_fraction 0.001 leaves fewer than 2 elites in an iteration; raise it or the sample counts");
  o = Defaults();
  o.initial_std = {0.1};
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem: initial_std, action_low and action_high need 4 values each");
  o = Defaults();
  o.noise_beta = 5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem.noise_beta must be in [0, 4] (0 = white noise; iCEM uses 2 to 3), got 5");
  o.noise_beta = 2;
  o.full_covariance = true;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem.noise_beta > 0 samples a diagonal Gaussian: set cem.full_covariance = false");
  o = Defaults();
  o.keep_elites = 1.5;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem.keep_elites must be in [0, 1] (a fraction of the elites), got 1.5");
  o.keep_elites = 1;
  o.samples = {400, 20};
  o.elite_fraction = 0.1;
  o.sample_mean = true;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem: 41 kept elites and the mean leave no new sample in an iteration of 20; lower cem.keep_elites or "
            "raise cem.samples");
  EXPECT_EQ(vmpc::testing::ErrorOf([] { CemPlanner p(CemOptions{}); }),
            "cem: action_low and action_high are not set: give the planner the robot's action space "
            "(robot.workspace().action_low and action_high)");
}

}  // namespace
}  // namespace vmpc::planning
