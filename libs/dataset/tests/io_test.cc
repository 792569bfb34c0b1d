#include "vmpc/dataset/io.h"

#include <H5Cpp.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/file_size_limit.h"
#include "vmpc/core/fs.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::dataset {
namespace {
namespace fs = std::filesystem;

using vmpc::testing::ErrorOf;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    traj_ = SynthTrajectory(testing::TinySynth(), 5);
    path_ = dir_.path() + "/" + TrajectoryFileName(5);
    WriteTrajectory(path_, traj_);
  }
  vmpc::testing::TempDir dir_;
  Trajectory traj_;
  std::string path_;
};

TEST_F(IoTest, RoundTripOfEveryField) {
  const Trajectory back = ReadTrajectory(path_);
  EXPECT_EQ(back.num_frames, 31);
  EXPECT_EQ(back.num_objects, traj_.num_objects);
#define VMPC_EXPECT_FIELD(name, type, dtype, presence, shape) \
  EXPECT_EQ(back.name, traj_.name) << #name;
  VMPC_TRAJECTORY_FIELDS(VMPC_EXPECT_FIELD)
#undef VMPC_EXPECT_FIELD
  const TrajectoryMeta &a = back.meta, &b = traj_.meta;
  EXPECT_EQ(a.schema_version, b.schema_version);
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.camera_names, b.camera_names);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.action_low, b.action_low);
  EXPECT_EQ(a.action_high, b.action_high);
  EXPECT_EQ(a.reflex, b.reflex);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.config_hash, b.config_hash);
  EXPECT_EQ(a.created_by, b.created_by);
}

TEST_F(IoTest, WithoutObjectFields) {
  Trajectory t = traj_;
  t.num_objects = 0;
  t.obj_pixels.clear();
  t.obj_poses.clear();
  WriteTrajectory(dir_.path() + "/traj_000001.h5", t);
  const auto info = ReadTrajectoryInfo(dir_.path() + "/traj_000001.h5");
  EXPECT_FALSE(info.has_objects);
  EXPECT_EQ(ReadTrajectory(info.path).obj_pixels.size(), 0u);
}

TEST_F(IoTest, EqualInputsGiveEqualBytes) {
  const std::string other = dir_.path() + "/traj_000006.h5";
  WriteTrajectory(other, traj_);
  EXPECT_EQ(ReadTextFile(path_), ReadTextFile(other));
}

TEST_F(IoTest, WindowMatchesFile) {
  const auto info = ReadTrajectoryInfo(path_);
  TrajectoryWindow w;
  ReadWindow(info, 4, 17, w);
  const std::size_t frame = 2 * 12 * 16 * 3;
  ASSERT_EQ(w.images.size(), 17 * frame);
  EXPECT_TRUE(std::equal(w.images.begin(), w.images.end(), traj_.images.begin() + 4 * frame));
  EXPECT_TRUE(std::equal(w.actions.begin(), w.actions.end(), traj_.actions.begin() + 4 * 4));
  EXPECT_TRUE(std::equal(w.states.begin(), w.states.end(), traj_.states.begin() + 4 * 5));
  EXPECT_TRUE(std::equal(w.obj_pixels.begin(), w.obj_pixels.end(), traj_.obj_pixels.begin() + 4 * 2 * 2 * 2));
  EXPECT_EQ(ErrorOf([&] { ReadWindow(info, 20, 17, w); }),
            path_ + ": window [20, 37) does not fit in 31 frames");
}

TEST_F(IoTest, FramesMatchFileInTheOrderAsked) {
  const std::size_t frame = 2 * 12 * 16 * 3;
  for (const int level : {4, 0}) {  // inflated here, and stored raw
    const std::string path = dir_.path() + "/traj_000007.h5";
    WriteOptions wo;
    wo.compression_level = level;
    WriteTrajectory(path, traj_, wo);
    const auto info = ReadTrajectoryInfo(path);
    std::vector<std::uint8_t> images;
    ReadFrames(info, {9, 2, 9, 30}, images);
    ASSERT_EQ(images.size(), 4 * frame);
    int i = 0;
    for (const int t : {9, 2, 9, 30}) {
      EXPECT_TRUE(std::equal(images.begin() + i * frame, images.begin() + (i + 1) * frame,
                             traj_.images.begin() + t * frame))
          << "frame " << t << ", compression " << level;
      ++i;
    }
    EXPECT_EQ(ErrorOf([&] { ReadFrames(info, {3, 31}, images); }), path + ": frame 31 does not exist (31 frames)");
  }
}

TEST_F(IoTest, TruncatedFileNamesTheFile) {
  const std::string bytes = ReadTextFile(path_);
  { std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2); }
  const std::string msg = ErrorOf([&] { ReadTrajectory(path_); });
  EXPECT_EQ(msg.rfind(path_ + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("truncated or corrupt"), std::string::npos) << msg;
}

TEST_F(IoTest, MissingFieldNamesTheField) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.unlink("gripper_closed");
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }), path_ + ": field 'gripper_closed' is missing");
}

TEST_F(IoTest, WrongDTypeNamesTheField) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.unlink("actions");
    hsize_t dims[2] = {30, 4};
    std::vector<double> zeros(120, 0.0);
    f.createDataSet("actions", H5::PredType::IEEE_F64LE, H5::DataSpace(2, dims)).write(zeros.data(), H5::PredType::NATIVE_DOUBLE);
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": field 'actions' has dtype float64, expected float32");
}

TEST_F(IoTest, WrongShapeNamesTheFieldAndDims) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.unlink("actions");
    hsize_t dims[2] = {29, 4};
    std::vector<float> zeros(116, 0.0f);
    f.createDataSet("actions", H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims)).write(zeros.data(), H5::PredType::NATIVE_FLOAT);
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": field 'actions' has shape 29×4, expected 30×4 (T=31 frames, C=2 cameras from camera_names, "
                    "H×W=12×16, N=2 objects)");
}

TEST_F(IoTest, WrongSchemaVersion) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    std::int32_t v = 2;
    f.openAttribute("schema_version").write(H5::PredType::NATIVE_INT32, &v);
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": schema_version is 2, this build of vmpc reads version 1; convert the dataset or use the vmpc "
                    "version that wrote it");
}

// Integer attributes are range-checked, never cast: 2^32 + 48 does not read as 48.
TEST_F(IoTest, IntegerAttributeOutOfRange) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.removeAttr("image_height");
    const std::int64_t v = (std::int64_t{1} << 32) + 12;
    f.createAttribute("image_height", H5::PredType::STD_I64LE, H5::DataSpace()).write(H5::PredType::NATIVE_INT64, &v);
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": attribute 'image_height' is 4294967308, expected 1..4096");
}

// A field whose shape is declared but whose data is not there (a few-byte
// file can declare any shape) is refused before anything is allocated.
TEST_F(IoTest, DeclaredButUnwrittenFieldIsRefused) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.unlink("actions");
    hsize_t dims[2] = {30, 4};
    f.createDataSet("actions", H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims));
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": field 'actions' stores 0 bytes, its shape needs 480 (truncated file?)");
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    f.unlink("states");
    hsize_t dims[2] = {1000000000, 5};
    f.createDataSet("states", H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims));
  }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": field 'states' declares 1000000000 frames, at most 100000 are read");
}

// NaN or Inf in stored actions or states is refused where it is read (it
// once reached training and crashed the backward pass).
TEST_F(IoTest, NonFiniteActionIsRefused) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    auto ds = f.openDataSet("actions");
    std::vector<float> a(30 * 4);
    ds.read(a.data(), H5::PredType::NATIVE_FLOAT);
    a[4 * 7 + 2] = std::nanf("");
    ds.write(a.data(), H5::PredType::NATIVE_FLOAT);
  }
  const std::string want = path_ + ": field 'actions' holds nan at frame 7; every action and state must be finite "
                                   "(corrupt file?)";
  EXPECT_EQ(ErrorOf([&] { ReadTrajectory(path_); }), want);
  const TrajectoryInfo info = ReadTrajectoryInfo(path_);
  TrajectoryWindow w;
  EXPECT_EQ(ErrorOf([&] { ReadWindow(info, 5, 4, w, false); }), want);
  EXPECT_NO_THROW(ReadWindow(info, 0, 7, w, false));  // frames before it
}

// The same for the simulator's object records: a NaN pixel once trained to NaN
// validation figures with exit 0.
TEST_F(IoTest, NonFiniteObjectRecordIsRefused) {
  ASSERT_GT(traj_.num_objects, 0);
  const std::size_t per_frame = traj_.obj_pixels.size() / 31;
  for (const char* field : {"obj_pixels", "obj_poses"}) {
    SetUp();
    {
      H5::H5File f(path_, H5F_ACC_RDWR);
      auto ds = f.openDataSet(field);
      std::vector<float> v(std::string(field) == "obj_pixels" ? traj_.obj_pixels.size() : traj_.obj_poses.size());
      ds.read(v.data(), H5::PredType::NATIVE_FLOAT);
      v[v.size() / 31 * 9 + 1] = -INFINITY;
      ds.write(v.data(), H5::PredType::NATIVE_FLOAT);
    }
    EXPECT_EQ(ErrorOf([&] { ReadTrajectory(path_); }), path_ + ": field '" + field + "' holds -inf at frame 9; every "
                                                          "object pixel and pose must be finite (corrupt file?)");
  }
  // a window reads the pixels (the trainers' object figures), not the poses
  const TrajectoryInfo info = ReadTrajectoryInfo(path_);
  TrajectoryWindow w;
  EXPECT_NO_THROW(ReadWindow(info, 8, 4, w, false));
  SetUp();
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    auto ds = f.openDataSet("obj_pixels");
    std::vector<float> v(traj_.obj_pixels.size());
    ds.read(v.data(), H5::PredType::NATIVE_FLOAT);
    v[per_frame * 9] = std::nanf("");
    ds.write(v.data(), H5::PredType::NATIVE_FLOAT);
  }
  EXPECT_EQ(ErrorOf([&] { ReadWindow(ReadTrajectoryInfo(path_), 8, 4, w, false); }),
            path_ + ": field 'obj_pixels' holds nan at frame 9; every object pixel and pose must be finite (corrupt "
                    "file?)");
}

// Action bounds that are not a box are refused with the file's name (they
// once reached deploy, hours of training later).
TEST_F(IoTest, ActionBoundsThatAreNotABoxAreRefused) {
  for (const bool inverted : {false, true}) {
    SetUp();
    {
      H5::H5File f(path_, H5F_ACC_RDWR);
      std::array<float, 4> low = traj_.meta.action_low;
      low[2] = inverted ? traj_.meta.action_high[2] + 1 : std::nanf("");
      f.openAttribute("action_low").write(H5::PredType::NATIVE_FLOAT, low.data());
    }
    const std::string error = ErrorOf([&] { ReadTrajectoryInfo(path_); });
    EXPECT_NE(error.find(path_ + ": attributes 'action_low' ["), std::string::npos) << error;
    EXPECT_NE(error.find("must be finite with low < high in every dimension (dimension 2 is not; corrupt file?)"),
              std::string::npos)
        << error;
  }
}

// What h5py writes for str values: variable-length UTF-8 strings, a scalar
// (robot, config_hash) and a list (camera_names), read as written.
TEST_F(IoTest, VariableLengthUtf8StringsAsH5pyWritesThemAreRead) {
  {
    H5::H5File f(path_, H5F_ACC_RDWR);
    H5::StrType utf8(H5::PredType::C_S1, H5T_VARIABLE);
    utf8.setCset(H5T_CSET_UTF8);
    f.removeAttr("camera_names");
    const char* names[2] = {"front", "c\xc3\xa4m"};  // "cäm"
    hsize_t n = 2;
    f.createAttribute("camera_names", utf8, H5::DataSpace(1, &n)).write(utf8, names);
    f.removeAttr("robot");
    f.createAttribute("robot", utf8, H5::DataSpace(H5S_SCALAR)).write(utf8, std::string("sim"));
  }
  const TrajectoryInfo info = ReadTrajectoryInfo(path_);
  EXPECT_EQ(info.meta.camera_names, (std::vector<std::string>{"front", "c\xc3\xa4m"}));
  EXPECT_EQ(info.meta.robot, "sim");
}

// Only regular files are trajectories: a FIFO would block the reader forever,
// a symlink loop once aborted the whole index.
TEST_F(IoTest, NotARegularFile) {
  const std::string fifo = dir_.path() + "/traj_000007.h5", loop = dir_.path() + "/traj_000008.h5";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(loop, loop);
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(fifo); }),
            fifo + ": not a regular file (a directory, FIFO or device); only regular files are trajectories");
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(loop); }),
            loop + ": cannot be opened: Too many levels of symbolic links");
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(dir_.path()); }),
            dir_.path() + ": not a regular file (a directory, FIFO or device); only regular files are trajectories");
}

TEST_F(IoTest, NotAnHdf5File) {
  { std::ofstream(path_, std::ios::trunc) << "hello"; }
  EXPECT_EQ(ErrorOf([&] { ReadTrajectoryInfo(path_); }),
            path_ + ": not a readable HDF5 file (truncated or corrupt?); delete it and re-run `vmpc collect` to "
                    "write it again");
}

TEST_F(IoTest, ExceptionDuringWriteLeavesNothing) {
  const std::string target = dir_.path() + "/traj_000007.h5";
  WriteOptions opts;
  opts.on_field_written = [](const char* field) {
    if (std::string(field) == "states") throw Error("disk full (simulated)");
  };
  EXPECT_THROW(WriteTrajectory(target, traj_, opts), Error);
  EXPECT_FALSE(fs::exists(target));
  for (const auto& e : fs::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().filename().string(), TrajectoryFileName(5)) << "left behind: " << e.path();
}

TEST_F(IoTest, CrashDuringWriteLeavesNoTrajectoryFile) {
  const std::string target = dir_.path() + "/traj_000008.h5";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // the child dies mid-write, with no destructors or clean-up
    WriteOptions opts;
    opts.on_field_written = [](const char*) { _exit(3); };
    WriteTrajectory(target, traj_, opts);
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 3);
  EXPECT_FALSE(fs::exists(target));
  int partial = 0;
  for (const auto& e : fs::directory_iterator(dir_.path()))
    if (IsPartialName(e.path().filename().string())) ++partial;
  EXPECT_EQ(partial, 0);  // HDF5 writes into memory: the disk sees only finished bytes, through a temporary
}

TEST_F(IoTest, InvalidTrajectoryIsRefusedBeforeWriting) {
  Trajectory t = traj_;
  t.states.resize(10);
  const std::string target = dir_.path() + "/traj_000009.h5";
  EXPECT_EQ(ErrorOf([&] { WriteTrajectory(target, t); }),
            target + ": field 'states' has 10 values, expected 155 (31×5)");
  EXPECT_FALSE(fs::exists(target));
}

// A full disk (here: a file-size limit, the same ENOSPC-like failure of
// write(2)) is a clear error naming the file, never a crash in HDF5's close,
// and leaves no file under the final name.
TEST_F(IoTest, FullDiskIsAClearError) {
  const std::string target = dir_.path() + "/traj_000010.h5";
  EXPECT_EQ(vmpc::testing::WithFileSizeLimit(4096, [&] {
              try {
                WriteTrajectory(target, traj_);
              } catch (const Error& e) {
                return std::string(e.what()) == "writing " + target + " failed: File too large" ? 0 : 4;
              }
              return 5;
            }),
            0);  // a crash in libhdf5's close would end the test binary
  EXPECT_FALSE(fs::exists(target));
}

// Files are written with checksummed metadata (the 1.10 format): a flipped
// byte in the file's header is a named read error caught by the checksum
// (with the old format such a byte could crash libhdf5).
TEST_F(IoTest, FlippedAttributeByteIsAnError) {
  std::string bytes = ReadTextFile(path_);
  ASSERT_EQ(bytes.compare(0, 8, "\x89HDF\r\n\x1a\n"), 0);
  EXPECT_EQ(bytes[8], 3) << "superblock version";
  const auto at = bytes.find("image_width");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 6] ^= 0x20;  // "image_Width": the header's checksum no longer matches
  { std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes; }
  const std::string msg = ErrorOf([&] { ReadTrajectoryInfo(path_); });
  EXPECT_EQ(msg.rfind(path_ + ": ", 0), 0u) << msg;
  EXPECT_EQ(msg.find("is missing"), std::string::npos) << "read past the checksum: " << msg;
}

// Where chunk `index` of `field` lies in the file: {offset, bytes}.
std::pair<std::uint64_t, std::uint64_t> ChunkAt(const std::string& path, const char* field, hsize_t index) {
  H5::H5File f(path, H5F_ACC_RDONLY);
  H5::DataSet ds = f.openDataSet(field);
  H5::DataSpace space = ds.getSpace();
  hsize_t offset[5] = {}, size = 0;
  haddr_t addr = 0;
  unsigned mask = 0;
  EXPECT_GE(H5Dget_chunk_info(ds.getId(), space.getId(), index, offset, &mask, &addr, &size), 0);
  return {addr, size};
}

void FlipByte(const std::string& path, std::uint64_t at) {
  std::string bytes = ReadTextFile(path);
  ASSERT_LT(at, bytes.size());
  bytes[at] ^= 0x01;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST_F(IoTest, FlippedDataByteIsAnError) {
  // every field's chunks carry a Fletcher-32 checksum: one flipped bit in the
  // data is a read error naming the file and field, never a changed value
  for (int level : {4, 0}) {
    for (const char* field : {"images", "actions", "states", "obj_pixels"}) {
      SCOPED_TRACE(std::string(field) + " at compression level " + std::to_string(level));
      WriteOptions options;
      options.compression_level = level;
      WriteTrajectory(path_, traj_, options);
      const auto [addr, size] = ChunkAt(path_, field, std::string(field) == "images" ? 3 : 0);
      ASSERT_GT(size, 4u);
      FlipByte(path_, addr + size / 2);
      const auto info = ReadTrajectoryInfo(path_);  // the header is intact
      const std::string whole = ErrorOf([&] { ReadTrajectory(path_); });
      EXPECT_EQ(whole.rfind(path_ + ": field '" + field + "' cannot be read (truncated or corrupt file?)", 0), 0u)
          << whole;
      TrajectoryWindow w;
      const std::string window = ErrorOf([&] { ReadWindow(info, 2, 5, w); });
      if (std::string(field) == "images")  // the loader's own chunk reader checks the sum itself
        EXPECT_EQ(window, path_ + ": field 'images' frame 3 fails its checksum (corrupt file?)");
      else
        EXPECT_EQ(window.rfind(path_ + ": field '" + field + "' cannot be read", 0), 0u) << window;
    }
  }
  std::vector<std::uint8_t> frames;
  WriteTrajectory(path_, traj_);
  ReadFrames(ReadTrajectoryInfo(path_), {3, 1}, frames);  // intact files still read through the same path
  EXPECT_TRUE(std::equal(frames.begin(), frames.begin() + frames.size() / 2, traj_.images.begin() + 3 * 2 * 12 * 16 * 3));
}

}  // namespace
}  // namespace vmpc::dataset
