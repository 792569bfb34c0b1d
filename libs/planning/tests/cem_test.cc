#include "vmpc/planning/cem.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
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
    CemOptions o;  // 5 × 4, 400/200/200 samples, 5 % elites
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
  CemOptions o;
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

TEST(Cem, PerStepWarmStartRegroupsByAveraging) {
  CemOptions o;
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
  CemPlanner a(CemOptions{}), b(CemOptions{});
  Bowl c1(Centre20(), Eigen::VectorXd::Ones(20)), c2(Centre20(), Eigen::VectorXd::Ones(20));
  EXPECT_EQ(a.Plan(c1).best, b.Plan(c2).best);
}

TEST(Cem, BadOptionsAreClearErrors) {
  CemOptions o;
  o.elite_fraction = 0.001;
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem.elite_fraction 0.001 leaves fewer than 2 elites in an iteration; raise it or the sample counts");
  o = CemOptions();
  o.initial_std = {0.1};
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { CemPlanner p(o); }),
            "cem: initial_std, action_low and action_high need 4 values each");
}

}  // namespace
}  // namespace vmpc::planning
