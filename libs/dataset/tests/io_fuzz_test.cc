// The trajectory reader against a few hundred mutations of one tiny valid file
// (truncations, bit flips in the header and the data, overwritten attribute
// values, zeroed blocks, appended bytes): each mutated file is either read
// back equal to the original or refused with a vmpc::Error that names it —
// never a crash, a hang or a changed value accepted.  Each case runs in a
// child process with a time limit, so a crash or a hang is a failed case, not
// a dead test binary.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/dataset/io.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::dataset {
namespace {

constexpr int kCases = 300;
constexpr unsigned kSecondsPerCase = 10;

bool SameMeta(const TrajectoryMeta& a, const TrajectoryMeta& b) {
  return a.schema_version == b.schema_version && a.robot == b.robot && a.camera_names == b.camera_names &&
         a.image_height == b.image_height && a.image_width == b.image_width && a.action_low == b.action_low &&
         a.action_high == b.action_high && a.reflex == b.reflex && a.seed == b.seed &&
         a.config_hash == b.config_hash && a.created_by == b.created_by;
}

bool SameTrajectory(const Trajectory& a, const Trajectory& b) {
  bool same = SameMeta(a.meta, b.meta) && a.num_frames == b.num_frames && a.num_objects == b.num_objects;
#define VMPC_SAME_FIELD(name, type, dtype, presence, shape) same = same && a.name == b.name;
  VMPC_TRAJECTORY_FIELDS(VMPC_SAME_FIELD)
#undef VMPC_SAME_FIELD
  return same;
}

// Every way the reader is used: the header, the whole file, a window through
// the loader's own chunk reader, frames out of order.  0 = equal to the
// original, 2 = a changed value was accepted (what changed is in `why`).
int ReadEverything(const std::string& path, const Trajectory& original, std::string* why) {
  const TrajectoryInfo info = ReadTrajectoryInfo(path);
  if (!SameMeta(info.meta, original.meta) || info.dims.T != original.num_frames) {
    *why = "the header was read with other values";
    return 2;
  }
  if (!SameTrajectory(ReadTrajectory(path), original)) {
    *why = "ReadTrajectory returned other values";
    return 2;
  }
  const Dims d = original.dims();
  const std::size_t frame = static_cast<std::size_t>(d.C) * d.H * d.W * 3;
  TrajectoryWindow w;
  ReadWindow(info, 3, 6, w);
  if (!std::equal(w.images.begin(), w.images.end(), original.images.begin() + 3 * frame) ||
      !std::equal(w.actions.begin(), w.actions.end(), original.actions.begin() + 3 * kActionDim) ||
      !std::equal(w.states.begin(), w.states.end(), original.states.begin() + 3 * kStateDim)) {
    *why = "ReadWindow returned other values";
    return 2;
  }
  std::vector<std::uint8_t> images;
  ReadFrames(info, {d.T - 1, 0}, images);
  if (!std::equal(images.begin(), images.begin() + frame, original.images.begin() + (d.T - 1) * frame) ||
      !std::equal(images.begin() + frame, images.end(), original.images.begin())) {
    *why = "ReadFrames returned other values";
    return 2;
  }
  return 0;
}

struct Mutation {
  std::string what;
  std::string bytes;
};

Mutation Mutate(const std::string& original, std::mt19937_64& rng, int kind) {
  auto pick = [&rng](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  Mutation m{"", original};
  std::string& b = m.bytes;
  switch (kind) {
    case 0: {  // truncated anywhere
      const std::size_t at = pick(b.size());
      b.resize(at);
      m.what = "truncated to " + std::to_string(at) + " bytes";
      break;
    }
    case 1: {  // one bit anywhere
      const std::size_t at = pick(b.size());
      const int bit = static_cast<int>(pick(8));
      b[at] = static_cast<char>(b[at] ^ (1 << bit));
      m.what = "bit " + std::to_string(bit) + " of byte " + std::to_string(at) + " flipped";
      break;
    }
    case 2: {  // one bit in the superblock and the root group's header
      const std::size_t at = pick(std::min<std::size_t>(b.size(), 1024));
      b[at] = static_cast<char>(b[at] ^ (1 << pick(8)));
      m.what = "a bit of header byte " + std::to_string(at) + " flipped";
      break;
    }
    case 3: {  // 1-8 bytes overwritten with random values
      const std::size_t at = pick(b.size()), n = std::min<std::size_t>(1 + pick(8), b.size() - at);
      for (std::size_t i = 0; i < n; ++i) b[at + i] = static_cast<char>(pick(256));
      m.what = std::to_string(n) + " bytes at " + std::to_string(at) + " overwritten";
      break;
    }
    case 4: {  // an attribute's value: bytes just after its name
      static const char* kNames[] = {"schema_version", "image_height", "image_width", "camera_names", "action_low",
                                     "reflex",         "seed",         "config_hash", "robot"};
      const char* name = kNames[pick(sizeof(kNames) / sizeof(kNames[0]))];
      const std::size_t found = b.find(name);
      const std::size_t at = std::min(b.size() - 1, (found == std::string::npos ? 0 : found) + pick(96));
      b[at] = static_cast<char>(pick(256));
      m.what = std::string("byte ") + std::to_string(at) + " after attribute " + name + " overwritten";
      break;
    }
    case 5: {  // a 64-byte block zeroed
      const std::size_t at = pick(b.size()), n = std::min<std::size_t>(64, b.size() - at);
      std::fill(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n), '\0');
      m.what = std::to_string(n) + " bytes zeroed at " + std::to_string(at);
      break;
    }
    default: {  // bytes appended
      const std::size_t n = 1 + pick(4096);
      for (std::size_t i = 0; i < n; ++i) b.push_back(static_cast<char>(pick(256)));
      m.what = std::to_string(n) + " bytes appended";
      break;
    }
  }
  return m;
}

TEST(IoFuzz, EveryMutationIsReadBackEqualOrRefusedWithTheFileNamed) {
  vmpc::testing::TempDir dir;
  auto options = testing::TinySynth();
  options.num_objects = 2;
  const Trajectory original = SynthTrajectory(options, 7);
  const std::string clean = dir.path() + "/" + TrajectoryFileName(7);
  WriteTrajectory(clean, original);
  const std::string bytes = ReadTextFile(clean);
  std::mt19937_64 rng(0x5eed);
  int equal = 0, refused = 0;
  for (int i = 0; i < kCases; ++i) {
    const Mutation m = Mutate(bytes, rng, i % 7);
    const std::string path = dir.path() + "/" + TrajectoryFileName(1000 + i);
    const std::string why_path = path + ".why";
    WriteTextFile(path, m.bytes);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {

      alarm(kSecondsPerCase);  // a hang ends in SIGALRM: a failed case
      int code = 0;
      std::string why;
      try {
        code = ReadEverything(path, original, &why);
      } catch (const Error& e) {
        why = e.what();
        code = why.rfind(path + ": ", 0) == 0 ? 1 : 4;
      } catch (const std::exception& e) {
        why = std::string("not a vmpc::Error: ") + e.what();
        code = 3;
      }
      std::ofstream(why_path) << why;
      _exit(code);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    std::string why;
    {
      std::ifstream in(why_path);
      std::getline(in, why, '\0');
    }
    SCOPED_TRACE("case " + std::to_string(i) + ": " + m.what);
    if (WIFSIGNALED(status)) {
      ADD_FAILURE() << "the reader died of signal " << WTERMSIG(status)
                    << (WTERMSIG(status) == SIGALRM ? " (a hang)" : "");
      continue;
    }
    const int code = WEXITSTATUS(status);
    EXPECT_TRUE(code == 0 || code == 1) << "exit " << code << ": " << why;
    equal += code == 0;
    refused += code == 1;
  }
  EXPECT_EQ(equal + refused, kCases);
  EXPECT_GT(refused, kCases / 3) << "most mutations hit something a reader must notice";
  std::printf("%d mutations: %d read back equal, %d refused with the file named\n", kCases, equal, refused);
}

}  // namespace
}  // namespace vmpc::dataset
