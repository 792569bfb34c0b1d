#include "vmpc/dataset/loader.h"

#include <torch/types.h>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::dataset {
namespace {

using vmpc::testing::ErrorOf;

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < 4; ++i)
      WriteTrajectory(dir_.path() + "/" + TrajectoryFileName(i), SynthTrajectory(testing::TinySynth(), i));
    index_ = IndexDataset(dir_.path());
  }
  LoaderSource All(double weight = 1.0) { return {&index_, {0, 1, 2, 3}, weight}; }
  vmpc::testing::TempDir dir_;
  DatasetIndex index_;
};

TEST_F(LoaderTest, WindowsMatchFileContentsInSpecLayout) {
  LoaderOptions opts;
  opts.batch_size = 3;
  opts.num_threads = 2;
  SequenceLoader loader({All()}, opts);
  const Batch b = loader.Next();
  EXPECT_EQ(b.images.sizes(), (std::vector<int64_t>{3, 17, 2, 3, 12, 16}));
  EXPECT_EQ(b.actions.sizes(), (std::vector<int64_t>{3, 16, 4}));
  EXPECT_EQ(b.states.sizes(), (std::vector<int64_t>{3, 17, 5}));
  EXPECT_EQ(b.obj_pixels.sizes(), (std::vector<int64_t>{3, 17, 2, 2, 2}));
  ASSERT_EQ(b.origins.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& o = b.origins[i];
    const Trajectory t = ReadTrajectory(index_.trajectories[o.trajectory].path);
    // pixel (x=5, y=7) of camera 1, green channel, at window frame 9
    const int f = o.t0 + 9;
    const float want = t.images[(((static_cast<size_t>(f) * 2 + 1) * 12 + 7) * 16 + 5) * 3 + 1] / 255.0f;
    EXPECT_FLOAT_EQ(b.images[i][9][1][1][7][5].item<float>(), want);
    EXPECT_FLOAT_EQ(b.actions[i][3][2].item<float>(), t.actions[(o.t0 + 3) * 4 + 2]);
    EXPECT_FLOAT_EQ(b.states[i][16][0].item<float>(), t.states[(o.t0 + 16) * 5 + 0]);
    EXPECT_FLOAT_EQ(b.obj_pixels[i][2][1][0][1].item<float>(), t.obj_pixels[(((o.t0 + 2) * 2 + 1) * 2 + 0) * 2 + 1]);
  }
  EXPECT_GE(b.images.min().item<float>(), 0.0f);
  EXPECT_LE(b.images.max().item<float>(), 1.0f);
}

TEST_F(LoaderTest, WaitSecondsCountsTheTimeNextSpentOnItsBatch) {
  for (int threads : {0, 2}) {
    LoaderOptions opts;
    opts.batch_size = 2;
    opts.num_threads = threads;
    SequenceLoader loader({All()}, opts);
    EXPECT_EQ(loader.wait_seconds(), 0.0) << threads;
    (void)loader.Get(5);  // a synchronous read for evaluation is not the trainer waiting
    EXPECT_EQ(loader.wait_seconds(), 0.0) << threads;
    (void)loader.Next();  // the first batch is always waited for: nothing was read before
    const double first = loader.wait_seconds();
    EXPECT_GT(first, 0.0) << threads;
    (void)loader.Next();
    EXPECT_GE(loader.wait_seconds(), first) << threads;
  }
}

TEST_F(LoaderTest, SameSeedSameBatchesWhateverTheThreads) {
  LoaderOptions opts;
  opts.batch_size = 4;
  opts.seed = 9;
  opts.num_threads = 0;
  SequenceLoader sync({All()}, opts);
  opts.num_threads = 2;
  SequenceLoader threaded({All()}, opts);
  opts.seed = 10;
  SequenceLoader other({All()}, opts);
  bool any_different = false;
  for (int k = 0; k < 5; ++k) {
    const Batch a = sync.Next(), b = threaded.Next(), c = other.Next();
    EXPECT_EQ(a.index, k);
    EXPECT_TRUE(torch::equal(a.images, b.images)) << "batch " << k;
    EXPECT_TRUE(torch::equal(a.actions, b.actions));
    any_different = any_different || !torch::equal(a.images, c.images);
  }
  EXPECT_TRUE(any_different);
}

TEST_F(LoaderTest, ShardsDrawDisjointBatchNumbersAndSeekResumes) {
  LoaderOptions opts;
  opts.batch_size = 2;
  opts.shard_count = 2;
  opts.shard_rank = 1;
  SequenceLoader rank1({All()}, opts);
  EXPECT_EQ(rank1.Next().index, 1);
  EXPECT_EQ(rank1.Next().index, 3);
  opts.shard_count = 1;
  opts.shard_rank = 0;
  SequenceLoader resumed({All()}, opts);
  resumed.SeekTo(7);
  const Batch b = resumed.Next();
  EXPECT_EQ(b.index, 7);
  EXPECT_TRUE(torch::equal(b.images, resumed.Get(7).images));
}

TEST_F(LoaderTest, MixesSourcesByWeight) {
  LoaderOptions opts;
  opts.batch_size = 50;
  opts.num_threads = 0;
  LoaderSource a{&index_, {0, 1}, 3.0}, b{&index_, {2, 3}, 1.0};
  SequenceLoader loader({a, b}, opts);
  int from_a = 0, total = 0;
  for (int k = 0; k < 4; ++k)
    for (const auto& o : loader.Next().origins) {
      from_a += o.source == 0;
      ++total;
      EXPECT_EQ(o.source == 0, o.trajectory < 2);
    }
  EXPECT_NEAR(static_cast<double>(from_a) / total, 0.75, 0.08);
}

TEST_F(LoaderTest, PickedFramesAreThoseOfTheWholeWindow) {
  LoaderOptions opts;
  opts.batch_size = 3;
  opts.seed = 4;
  opts.num_threads = 0;
  SequenceLoader whole({All()}, opts);
  // the picker sees the window's obj_pixels and the example: frames depend on both
  std::vector<at::Tensor> seen;
  opts.pick_frames = [&seen](std::int64_t k, int b, const at::Tensor& obj_pixels) {
    seen.push_back(obj_pixels.clone());
    return std::vector<int>{static_cast<int>(k + b) % 17, 16, 0, 16};
  };
  SequenceLoader picked({All()}, opts);
  const Batch w = whole.Get(5), p = picked.Get(5);
  ASSERT_EQ(p.images.sizes(), (std::vector<int64_t>{3, 4, 2, 3, 12, 16}));
  EXPECT_TRUE(p.actions.equal(w.actions));
  EXPECT_TRUE(p.states.equal(w.states));
  EXPECT_TRUE(p.obj_pixels.equal(w.obj_pixels));
  ASSERT_EQ(p.picked.size(), 3u);
  ASSERT_EQ(seen.size(), 3u);
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(p.origins[b].t0, w.origins[b].t0);
    EXPECT_EQ(p.picked[b], (std::vector<int>{(5 + b) % 17, 16, 0, 16}));
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(p.images[b][i].equal(w.images[b][p.picked[b][i]])) << b << " " << i;
    EXPECT_TRUE(seen[b].equal(w.obj_pixels[b]));
  }
  EXPECT_TRUE(w.picked.empty());

  opts.pick_frames = [](std::int64_t, int b, const at::Tensor&) { return std::vector<int>(b == 0 ? 2 : 3, 1); };
  EXPECT_EQ(ErrorOf([&] { SequenceLoader({All()}, opts).Get(2); }),
            "the loader's pick_frames returned 3 frames for example 1 of batch 2 but 2 for example 0; every example "
            "needs as many");
  opts.pick_frames = [](std::int64_t, int, const at::Tensor&) { return std::vector<int>{0, 17}; };
  EXPECT_EQ(ErrorOf([&] { SequenceLoader({All()}, opts).Get(2); }),
            "the loader's pick_frames returned frame 17 for example 0 of batch 2; frames of a window are in [0, 17)");
  opts.pick_frames = [](std::int64_t, int, const at::Tensor&) { return std::vector<int>{}; };
  EXPECT_EQ(ErrorOf([&] { SequenceLoader({All()}, opts).Get(2); }),
            "the loader's pick_frames returned no frames for example 0 of batch 2");
}

TEST_F(LoaderTest, BadOptionsAreClearErrors) {
  LoaderOptions opts;
  opts.window_length = 40;
  try {
    SequenceLoader loader({All()}, opts);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), index_.trajectories[0].path + ": has 31 frames, fewer than the window length 40");
  }
  opts.window_length = 17;
  LoaderSource empty{&index_, {}, 1.0};
  EXPECT_THROW(SequenceLoader({empty}, opts), Error);
  EXPECT_THROW(SequenceLoader({All(0.0)}, opts), Error);
}

}  // namespace
}  // namespace vmpc::dataset
