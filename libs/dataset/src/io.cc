#include "vmpc/dataset/io.h"

#include <H5Cpp.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "vmpc/core/error.h"
#include "vmpc/core/text.h"
#include "vmpc/core/fs.h"

namespace vmpc::dataset {
namespace {

// What a trajectory file may declare; beyond it a file is refused before
// anything is allocated (a few-byte file can declare any shape).
constexpr std::int64_t kMaxImageSide = 4096;
constexpr std::size_t kMaxCameras = 16;
constexpr std::uint64_t kMaxFrames = 100000;
constexpr std::uint64_t kMaxObjects = 1000;
constexpr std::size_t kMaxString = 65536;

std::uint64_t DTypeSize(DType t) { return t == DType::kUInt8 ? 1 : 4; }

// Bob Jenkins' lookup3 hashlittle, byte by byte: HDF5's metadata checksum.
std::uint32_t Lookup3(const std::uint8_t* k, std::size_t length, std::uint32_t initval) {
  auto rot = [](std::uint32_t x, int r) { return (x << r) | (x >> (32 - r)); };
  std::uint32_t a, b, c;
  a = b = c = 0xdeadbeef + static_cast<std::uint32_t>(length) + initval;
  auto word = [](const std::uint8_t* p) {
    return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
  };
  while (length > 12) {
    a += word(k);
    b += word(k + 4);
    c += word(k + 8);
    a -= c; a ^= rot(c, 4);  c += b;
    b -= a; b ^= rot(a, 6);  a += c;
    c -= b; c ^= rot(b, 8);  b += a;
    a -= c; a ^= rot(c, 16); c += b;
    b -= a; b ^= rot(a, 19); a += c;
    c -= b; c ^= rot(b, 4);  b += a;
    length -= 12;
    k += 12;
  }
  if (length == 0) return c;
  std::uint8_t tail[12] = {};  // the last 1-12 bytes, zero-padded
  std::copy(k, k + length, tail);
  a += word(tail);
  b += word(tail + 4);
  c += word(tail + 8);
  c ^= b; c -= rot(b, 14);
  a ^= c; a -= rot(c, 11);
  b ^= a; b -= rot(a, 25);
  c ^= b; c -= rot(b, 16);
  a ^= c; a -= rot(c, 4);
  b ^= a; b -= rot(a, 14);
  c ^= b; c -= rot(b, 24);
  return c;
}

// HDF5's Fletcher-32 (H5_checksum_fletcher32: big-endian 16-bit words, an
// odd last byte as the high half of a word), the checksum that its fletcher32
// filter appends to every chunk, little-endian.
std::uint32_t Fletcher32(const std::uint8_t* data, std::size_t bytes) {
  std::uint32_t sum1 = 0, sum2 = 0;
  std::size_t words = bytes / 2;
  while (words) {
    std::size_t block = std::min<std::size_t>(words, 360);  // no overflow before the reduction
    words -= block;
    for (; block; --block, data += 2) {
      sum1 += std::uint32_t{data[0]} << 8 | data[1];
      sum2 += sum1;
    }
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (bytes % 2) {
    sum1 += std::uint32_t{*data} << 8;
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return sum2 << 16 | sum1;
}

// H5Fget_file_image (HDF5 1.10.8) returns a version-2 superblock whose
// checksum predates the flags and end-of-file address it wrote into the copy;
// the bytes are re-checksummed here (a no-op once the library gets it right).
void FixSuperblockChecksum(std::string& image) {
  auto* b = reinterpret_cast<std::uint8_t*>(image.data());
  if (image.size() < 48 || (b[8] != 2 && b[8] != 3) || b[9] != 8 || b[10] != 8) return;  // v2/v3, 8-byte offsets: 48 bytes
  const std::uint32_t sum = Lookup3(b, 44, 0);
  for (int i = 0; i < 4; ++i) b[44 + i] = static_cast<std::uint8_t>(sum >> (8 * i));
}

const H5::PredType& FileType(DType t) { return t == DType::kUInt8 ? H5::PredType::STD_U8LE : H5::PredType::IEEE_F32LE; }
const H5::PredType& MemType(DType t) { return t == DType::kUInt8 ? H5::PredType::NATIVE_UINT8 : H5::PredType::NATIVE_FLOAT; }

struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
void Quiet() { static QuietHdf5 q; }

std::vector<hsize_t> ToH(const std::vector<std::uint64_t>& v) { return {v.begin(), v.end()}; }

// --- attributes -----------------------------------------------------------

// Strings are written fixed-length, inside the attribute (and so under the
// object header's checksum): variable-length strings live in the global
// heap, which has no checksum, and a corrupt heap can hang libhdf5.  Files of
// before hold variable-length strings; both are read.
H5::StrType FixedString(std::size_t bytes) {
  H5::StrType st(H5::PredType::C_S1, std::max<std::size_t>(bytes, 1));
  st.setStrpad(H5T_STR_NULLPAD);
  return st;
}

void PutString(H5::H5File& f, const char* name, const std::string& value) {
  auto st = FixedString(value.size());
  f.createAttribute(name, st, H5::DataSpace(H5S_SCALAR)).write(st, value.c_str());
}
void PutStrings(H5::H5File& f, const char* name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  auto st = FixedString(width);
  std::string packed(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) std::copy(values[i].begin(), values[i].end(), &packed[i * width]);
  hsize_t n = values.size();
  f.createAttribute(name, st, H5::DataSpace(1, &n)).write(st, packed.data());
}
template <typename T>
void PutScalar(H5::H5File& f, const char* name, const H5::PredType& file_type, const H5::PredType& mem_type, T v) {
  f.createAttribute(name, file_type, H5::DataSpace(H5S_SCALAR)).write(mem_type, &v);
}
void PutFloats(H5::H5File& f, const char* name, const float* v, hsize_t n) {
  f.createAttribute(name, H5::PredType::IEEE_F32LE, H5::DataSpace(1, &n)).write(H5::PredType::NATIVE_FLOAT, v);
}

struct AttrReader {
  H5::H5File& f;
  const std::string& path;

  H5::Attribute Open(const char* name) {
    VMPC_CHECK(f.attrExists(name), path, ": attribute '", name, "' is missing (not a vmpc trajectory file?)");
    return f.openAttribute(name);
  }
  std::string String(const char* name) {
    auto a = Open(name);
    VMPC_CHECK(a.getTypeClass() == H5T_STRING && a.getSpace().getSimpleExtentNdims() == 0, path,
               ": attribute '", name, "' must be a string");
    const H5::StrType st = a.getStrType();
    if (st.isVariableStr()) {
      std::string s;
      a.read(st, s);
      return s;
    }
    VMPC_CHECK(st.getSize() <= kMaxString, path, ": attribute '", name, "' declares a ", st.getSize(),
               "-byte string, at most ", kMaxString, " are read");
    std::string s(st.getSize(), '\0');
    a.read(st, s.data());
    return s.substr(0, s.find('\0'));
  }
  std::vector<std::string> Strings(const char* name) {
    auto a = Open(name);
    auto space = a.getSpace();
    VMPC_CHECK(a.getTypeClass() == H5T_STRING && space.getSimpleExtentNdims() == 1, path, ": attribute '", name,
               "' must be a 1-D array of strings");
    hsize_t n = 0;
    space.getSimpleExtentDims(&n);
    VMPC_CHECK(n <= kMaxCameras, path, ": attribute '", name, "' lists ", n, " strings, at most ", kMaxCameras,
               " are read");
    const H5::StrType fixed = a.getStrType();
    if (!fixed.isVariableStr()) {
      const std::size_t width = fixed.getSize();
      VMPC_CHECK(width <= kMaxString, path, ": attribute '", name, "' declares ", width, "-byte strings, at most ",
                 kMaxString, " are read");
      std::string packed(width * n, '\0');
      a.read(fixed, packed.data());
      std::vector<std::string> out;
      for (hsize_t i = 0; i < n; ++i) {
        const std::string s = packed.substr(i * width, width);
        out.push_back(s.substr(0, s.find('\0')));
      }
      return out;
    }
    // read in the file's own string type: its character set (UTF-8, as h5py
    // writes a list of str; ASCII) cannot be converted by HDF5 into the other
    std::vector<char*> ptrs(n, nullptr);
    a.read(fixed, ptrs.data());
    std::vector<std::string> out;
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(fixed.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
    return out;
  }
  std::int64_t Int(const char* name) {
    auto a = Open(name);
    VMPC_CHECK(a.getTypeClass() == H5T_INTEGER && a.getSpace().getSimpleExtentNdims() == 0, path,
               ": attribute '", name, "' must be an integer scalar");
    std::int64_t v = 0;
    a.read(H5::PredType::NATIVE_INT64, &v);
    return v;
  }
  /// An integer attribute that must lie in [lo, hi] (never cast unchecked).
  int IntIn(const char* name, std::int64_t lo, std::int64_t hi) {
    const std::int64_t v = Int(name);
    VMPC_CHECK(v >= lo && v <= hi, path, ": attribute '", name, "' is ", v, ", expected ", lo, "..", hi);
    return static_cast<int>(v);
  }
  std::uint64_t UInt(const char* name) {
    auto a = Open(name);
    VMPC_CHECK(a.getTypeClass() == H5T_INTEGER && a.getSpace().getSimpleExtentNdims() == 0, path,
               ": attribute '", name, "' must be an integer scalar");
    std::uint64_t v = 0;
    a.read(H5::PredType::NATIVE_UINT64, &v);
    return v;
  }
  void Floats(const char* name, float* out, hsize_t n) {
    auto a = Open(name);
    auto space = a.getSpace();
    hsize_t have = 0;
    const bool ok = a.getTypeClass() == H5T_FLOAT && space.getSimpleExtentNdims() == 1 &&
                    (space.getSimpleExtentDims(&have), have == n);
    VMPC_CHECK(ok, path, ": attribute '", name, "' must be ", n, " floats");
    a.read(H5::PredType::NATIVE_FLOAT, out);
  }
};

// --- datasets -------------------------------------------------------------

std::vector<std::uint64_t> DatasetShape(const H5::DataSet& ds) {
  auto space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(rank);
  space.getSimpleExtentDims(dims.data());
  return {dims.begin(), dims.end()};
}

bool HasDType(const H5::DataSet& ds, DType want) {
  const auto cls = ds.getTypeClass();
  if (want == DType::kUInt8) {
    if (cls != H5T_INTEGER) return false;
    auto it = ds.getIntType();
    return it.getSize() == 1 && it.getSign() == H5T_SGN_NONE;
  }
  return cls == H5T_FLOAT && ds.getFloatType().getSize() == 4;
}

std::string DescribeType(const H5::DataSet& ds) {
  const auto cls = ds.getTypeClass();
  const size_t size = ds.getDataType().getSize();
  if (cls == H5T_INTEGER) return StrCat(ds.getIntType().getSign() == H5T_SGN_NONE ? "uint" : "int", 8 * size);
  if (cls == H5T_FLOAT) return StrCat("float", 8 * size);
  return "a non-numeric type";
}

H5::H5File OpenFile(const std::string& path) {
  Quiet();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  VMPC_CHECK(!ec || ec == std::errc::no_such_file_or_directory, path, ": cannot be opened: ", ec.message());
  VMPC_CHECK(std::filesystem::exists(status), path, ": no such file");
  VMPC_CHECK(std::filesystem::is_regular_file(status), path,
             ": not a regular file (a directory, FIFO or device); only regular files are trajectories");
  try {
    return H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    Fail(path, ": not a readable HDF5 file (truncated or corrupt?); delete it and re-run `vmpc collect` to "
               "write it again");
  }
}

TrajectoryInfo ReadInfoFrom(H5::H5File& f, const std::string& path) {
  TrajectoryInfo info;
  info.path = path;
  AttrReader attrs{f, path};
  TrajectoryMeta& m = info.meta;
  m.schema_version = attrs.IntIn("schema_version", 1, 1000000);
  VMPC_CHECK(m.schema_version == kSchemaVersion, path, ": schema_version is ", m.schema_version,
             ", this build of vmpc reads version ", kSchemaVersion,
             "; convert the dataset or use the vmpc version that wrote it");
  m.robot = attrs.String("robot");
  m.camera_names = attrs.Strings("camera_names");
  m.image_height = attrs.IntIn("image_height", 1, kMaxImageSide);
  m.image_width = attrs.IntIn("image_width", 1, kMaxImageSide);
  attrs.Floats("action_low", m.action_low.data(), kActionDim);
  attrs.Floats("action_high", m.action_high.data(), kActionDim);
  for (int k = 0; k < kActionDim; ++k)
    VMPC_CHECK(std::isfinite(m.action_low[k]) && std::isfinite(m.action_high[k]) && m.action_low[k] < m.action_high[k],
               path, ": attributes 'action_low' ", ListString(m.action_low), " and 'action_high' ",
               ListString(m.action_high), " must be finite with low < high in every dimension (dimension ", k,
               " is not; corrupt file?)");
  m.reflex = attrs.IntIn("reflex", 0, 1) != 0;
  m.seed = attrs.UInt("seed");
  m.config_hash = attrs.String("config_hash");
  m.created_by = attrs.String("created_by");
  VMPC_CHECK(!m.camera_names.empty(), path, ": attribute 'camera_names' is empty");

  // frames and objects come from the datasets themselves
  VMPC_CHECK(f.nameExists("states"), path, ": field 'states' is missing");
  const auto state_shape = DatasetShape(f.openDataSet("states"));
  VMPC_CHECK(!state_shape.empty(), path, ": field 'states' has no dimensions");
  VMPC_CHECK(state_shape[0] <= kMaxFrames, path, ": field 'states' declares ", state_shape[0], " frames, at most ",
             kMaxFrames, " are read");
  Dims d{static_cast<int>(state_shape[0]), static_cast<int>(m.camera_names.size()), m.image_height,
         m.image_width, 0};
  const bool has_pixels = f.nameExists("obj_pixels");
  if (has_pixels) {
    const auto s = DatasetShape(f.openDataSet("obj_pixels"));
    VMPC_CHECK(s.size() == 4, path, ": field 'obj_pixels' must have 4 dimensions (T×C×N×2), got ", ShapeString(s));
    VMPC_CHECK(s[2] <= kMaxObjects, path, ": field 'obj_pixels' declares ", s[2], " objects, at most ", kMaxObjects,
               " are read");
    d.N = static_cast<int>(s[2]);
  }
  info.has_objects = has_pixels;
  for (const FieldSpec& field : Fields()) {
    const bool present = f.nameExists(field.name);
    if (field.presence == Presence::kObjects && !has_pixels) {
      VMPC_CHECK(!present, path, ": field '", field.name, "' is present but 'obj_pixels' is missing");
      continue;
    }
    VMPC_CHECK(present, path, ": field '", field.name, "' is missing");
    auto ds = f.openDataSet(field.name);
    VMPC_CHECK(HasDType(ds, field.dtype), path, ": field '", field.name, "' has dtype ", DescribeType(ds),
               ", expected ", DTypeName(field.dtype));
    const auto have = DatasetShape(ds);
    const auto want = field.shape(d);
    VMPC_CHECK(have == want, path, ": field '", field.name, "' has shape ", ShapeString(have), ", expected ",
               ShapeString(want), " (T=", d.T, " frames, C=", d.C, " cameras from camera_names, H×W=", d.H, "×",
               d.W, ", N=", d.N, " objects)");
    // the data is there: a few-byte file declaring a huge shape is refused here, not by the allocator
    std::uint64_t elements = 1;
    for (auto n : want) elements *= n;
    const H5::DSetCreatPropList dcpl = ds.getCreatePlist();
    if (dcpl.getLayout() == H5D_CHUNKED) {
      std::vector<hsize_t> chunk(want.size(), 0);
      VMPC_CHECK(dcpl.getChunk(static_cast<int>(chunk.size()), chunk.data()) == static_cast<int>(chunk.size()), path,
                 ": field '", field.name, "' has an unreadable chunk layout (corrupt file?)");
      hsize_t expected = 1;
      for (std::size_t k = 0; k < want.size(); ++k) {
        VMPC_CHECK(chunk[k] >= 1, path, ": field '", field.name, "' has an empty chunk dimension (corrupt file?)");
        expected *= (want[k] + chunk[k] - 1) / chunk[k];
      }
      hsize_t chunks = 0;
      const H5::DataSpace space = ds.getSpace();
      VMPC_CHECK(H5Dget_num_chunks(ds.getId(), space.getId(), &chunks) >= 0 && chunks == expected, path, ": field '",
                 field.name, "' stores ", chunks, " of its ", expected, " chunks (truncated file?)");
    } else {
      VMPC_CHECK(ds.getStorageSize() == elements * DTypeSize(field.dtype), path, ": field '", field.name,
                 "' stores ", ds.getStorageSize(), " bytes, its shape needs ", elements * DTypeSize(field.dtype),
                 " (truncated file?)");
    }
  }
  VMPC_CHECK(d.T >= 2, path, ": a trajectory needs at least 2 frames, the file has ", d.T);
  info.dims = d;
  return info;
}

// Reads rows [t0, t0+count) of a dataset whose first dimension is time.
void ReadRows(H5::H5File& f, const std::string& path, const FieldSpec& field, const Dims& d, int t0, int count,
              void* out) {
  try {
    auto ds = f.openDataSet(field.name);
    auto shape = ToH(field.shape(d));
    auto fspace = ds.getSpace();
    std::vector<hsize_t> start(shape.size(), 0), extent = shape;
    start[0] = static_cast<hsize_t>(t0);
    extent[0] = static_cast<hsize_t>(count);
    fspace.selectHyperslab(H5S_SELECT_SET, extent.data(), start.data());
    H5::DataSpace mspace(static_cast<int>(extent.size()), extent.data());
    ds.read(out, MemType(field.dtype), mspace, fspace);
  } catch (const H5::Exception& e) {
    Fail(path, ": field '", field.name, "' cannot be read (truncated or corrupt file?): ", e.getDetailMsg());
  }
}

// Reads the image frames `frames` (in that order) chunk by chunk with
// H5Dread_chunk and inflates them here rather than inside HDF5: the library
// holds one global lock, so decompressing outside it lets the loader's threads
// run in parallel.  Returns false (nothing read) for a layout it does not
// know, and the caller falls back to ordinary hyperslab reads.
bool ReadImageChunks(H5::H5File& f, const std::string& path, const Dims& d, const std::vector<int>& frames,
                     std::uint8_t* out) {
  auto ds = f.openDataSet("images");
  auto dcpl = ds.getCreatePlist();
  if (dcpl.getLayout() != H5D_CHUNKED) return false;
  hsize_t chunk[5] = {0, 0, 0, 0, 0};
  if (dcpl.getChunk(5, chunk) != 5 || chunk[0] != 1) return false;
  const std::size_t frame = static_cast<std::size_t>(d.C) * d.H * d.W * 3;
  if (chunk[1] * chunk[2] * chunk[3] * chunk[4] != frame) return false;
  // the pipelines WriteTrajectory writes: [deflate] [fletcher32], in that
  // order (files of before the checksums have none)
  const int filters = dcpl.getNfilters();
  int deflate = -1, fletcher = -1;  // their places in the pipeline
  for (int i = 0; i < filters; ++i) {
    unsigned int flags = 0, values[8];
    size_t nvalues = 8;
    char name[32];
    unsigned int config = 0;
    const H5Z_filter_t id = dcpl.getFilter(i, flags, nvalues, values, sizeof(name), name, config);
    if (id == H5Z_FILTER_DEFLATE && deflate < 0 && fletcher < 0) {
      deflate = i;
    } else if (id == H5Z_FILTER_FLETCHER32 && fletcher < 0) {
      fletcher = i;
    } else {
      return false;
    }
  }
  std::vector<std::uint8_t> packed;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int t = frames[i];
    const hsize_t offset[5] = {static_cast<hsize_t>(t), 0, 0, 0, 0};
    hsize_t bytes = 0;
    std::uint32_t mask = 0;
    VMPC_CHECK(H5Dget_chunk_storage_size(ds.getId(), offset, &bytes) >= 0 && bytes > 0, path,
               ": field 'images' frame ", t, " cannot be read (truncated or corrupt file?)");
    packed.resize(bytes);
    VMPC_CHECK(H5Dread_chunk(ds.getId(), H5P_DEFAULT, offset, &mask, packed.data()) >= 0, path,
               ": field 'images' frame ", t, " cannot be read (truncated or corrupt file?)");
    if (fletcher >= 0 && !(mask & (1u << fletcher))) {  // the checksum of the bytes before it, little-endian
      VMPC_CHECK(bytes > 4, path, ": field 'images' frame ", t, " is too short for its checksum (corrupt file?)");
      bytes -= 4;
      const std::uint8_t* c = packed.data() + bytes;
      const std::uint32_t stored =
          std::uint32_t{c[0]} | std::uint32_t{c[1]} << 8 | std::uint32_t{c[2]} << 16 | std::uint32_t{c[3]} << 24;
      VMPC_CHECK(stored == Fletcher32(packed.data(), bytes), path, ": field 'images' frame ", t,
                 " fails its checksum (corrupt file?)");
      packed.resize(bytes);
    }
    std::uint8_t* dst = out + frame * i;
    if (deflate < 0 || (mask & (1u << deflate))) {  // stored raw (the deflate filter was skipped)
      VMPC_CHECK(bytes == frame, path, ": field 'images' frame ", t, " has ", bytes, " bytes, expected ", frame);
      std::copy(packed.begin(), packed.end(), dst);
    } else {
      uLongf len = static_cast<uLongf>(frame);
      const int rc = uncompress(dst, &len, packed.data(), static_cast<uLong>(bytes));
      VMPC_CHECK(rc == Z_OK && len == frame, path, ": field 'images' frame ", t,
                 " does not decompress (corrupt file?)");
    }
  }
  return true;
}

// Stored actions, states and object records are finite: a NaN or Inf (a
// corrupt or hand-made file) is refused where it is read, never passed on to
// training.
void CheckFinite(const std::string& path, const char* field, const float* v, std::size_t n, int t0, int per_frame) {
  const bool objects = std::string(field).rfind("obj_", 0) == 0;
  for (std::size_t i = 0; i < n; ++i)
    VMPC_CHECK(std::isfinite(v[i]), path, ": field '", field, "' holds ", v[i], " at frame ",
               t0 + static_cast<int>(i / per_frame), "; every ",
               objects ? "object pixel and pose" : "action and state", " must be finite (corrupt file?)");
}

const FieldSpec& FieldNamed(const char* name) {
  for (const auto& f : Fields())
    if (std::string(f.name) == name) return f;
  Fail("no field named ", name);
}

}  // namespace

void WriteTrajectory(const std::string& path, const Trajectory& traj, const WriteOptions& options) {
  Quiet();
  ValidateTrajectory(traj, path);
  VMPC_CHECK(options.compression_level >= 0 && options.compression_level <= 9,
             "compression_level must be in [0, 9], got ", options.compression_level);
  const Dims d = traj.dims();
  // HDF5 writes into memory (the core driver, no backing store) and the bytes
  // go to disk through checked writes: a full disk is an error naming the
  // file, not a crash in libhdf5's close, and the file appears only complete
  std::string bytes;
  try {
    H5::FileCreatPropList fcpl;
    H5Pset_obj_track_times(fcpl.getId(), false);  // no time stamps: equal inputs, equal bytes
    // the 1.10 format: superblock 3 with checksummed metadata, chunk indexes
    // included (single-chunk and fixed-array indexes; 1.8's v1 B-trees have
    // no checksum), so a corrupt header, attribute or chunk address is a read
    // error instead of a crash inside libhdf5 or a wrong chunk read
    H5::FileAccPropList fapl;
    H5Pset_libver_bounds(fapl.getId(), H5F_LIBVER_V110, H5F_LIBVER_V110);
    H5Pset_fapl_core(fapl.getId(), 1 << 20, /*backing_store=*/false);
    H5::H5File f(path, H5F_ACC_TRUNC, fcpl, fapl);
    const TrajectoryMeta& m = traj.meta;
    PutScalar<std::int32_t>(f, "schema_version", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32, m.schema_version);
    PutString(f, "robot", m.robot);
    PutStrings(f, "camera_names", m.camera_names);
    PutScalar<std::int32_t>(f, "image_height", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32, m.image_height);
    PutScalar<std::int32_t>(f, "image_width", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32, m.image_width);
    PutFloats(f, "action_low", m.action_low.data(), kActionDim);
    PutFloats(f, "action_high", m.action_high.data(), kActionDim);
    PutScalar<std::uint8_t>(f, "reflex", H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, m.reflex ? 1 : 0);
    PutScalar<std::uint64_t>(f, "seed", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64, m.seed);
    PutString(f, "config_hash", m.config_hash);
    PutString(f, "created_by", m.created_by);

    for (int i = 0; i < kNumFields; ++i) {
      const FieldSpec& field = Fields()[i];
      if (field.presence == Presence::kObjects && d.N == 0) continue;
      const auto shape = ToH(field.shape(d));
      H5::DSetCreatPropList dcpl;
      H5Pset_obj_track_times(dcpl.getId(), false);
      // every field chunked and each chunk checksummed (Fletcher-32, which
      // HDF5 verifies on every read): a flipped byte is an error, never a
      // changed value; images one chunk per frame (a window read touches only
      // its frames), the small fields one chunk each
      std::vector<hsize_t> chunk = shape;
      const bool images = std::string(field.name) == "images";
      if (images) chunk[0] = 1;
      dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
      if (images && options.compression_level > 0) dcpl.setDeflate(options.compression_level);
      dcpl.setFletcher32();
      H5::DataSpace space(static_cast<int>(shape.size()), shape.data());
      auto ds = f.createDataSet(field.name, FileType(field.dtype), space, dcpl);
      ds.write(GetField(const_cast<Trajectory&>(traj), i).data, MemType(field.dtype));
      if (options.on_field_written) options.on_field_written(field.name);
    }
    f.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(f.getId(), nullptr, 0);
    VMPC_CHECK(size > 0, path, ": writing failed: HDF5 returned no file image");
    bytes.resize(static_cast<std::size_t>(size));
    VMPC_CHECK(H5Fget_file_image(f.getId(), bytes.data(), bytes.size()) == size, path,
               ": writing failed: HDF5 returned a short file image");
    f.close();
  } catch (const H5::Exception& e) {
    Fail(path, ": writing failed: ", e.getDetailMsg());
  }
  FixSuperblockChecksum(bytes);
  WriteTextFile(path, bytes);  // a temporary renamed into place; "writing <path> failed: <errno>" on a full disk
}

TrajectoryInfo ReadTrajectoryInfo(const std::string& path) {
  H5::H5File f = OpenFile(path);
  try {
    return ReadInfoFrom(f, path);
  } catch (const H5::Exception& e) {
    Fail(path, ": cannot be read (truncated or corrupt file?): ", e.getDetailMsg());
  }
}

Trajectory ReadTrajectory(const std::string& path) {
  H5::H5File f = OpenFile(path);
  TrajectoryInfo info;
  try {
    info = ReadInfoFrom(f, path);
  } catch (const H5::Exception& e) {
    Fail(path, ": cannot be read (truncated or corrupt file?): ", e.getDetailMsg());
  }
  Trajectory traj;
  traj.meta = info.meta;
  traj.num_frames = info.dims.T;
  traj.num_objects = info.dims.N;
  for (int i = 0; i < kNumFields; ++i) {
    const FieldSpec& field = Fields()[i];
    if (field.presence == Presence::kObjects && !info.has_objects) continue;
    std::size_t n = 1;
    for (auto s : field.shape(info.dims)) n *= s;
    // resize through the generated members
    int k = 0;
#define VMPC_RESIZE(name, type, dtype, presence, shape) \
  if (k++ == i) traj.name.resize(n);
    VMPC_TRAJECTORY_FIELDS(VMPC_RESIZE)
#undef VMPC_RESIZE
    ReadRows(f, path, field, info.dims, 0, static_cast<int>(field.shape(info.dims)[0]), GetField(traj, i).data);
  }
  CheckFinite(path, "actions", traj.actions.data(), traj.actions.size(), 0, kActionDim);
  CheckFinite(path, "states", traj.states.data(), traj.states.size(), 0, kStateDim);
  const Dims& d = info.dims;
  CheckFinite(path, "obj_pixels", traj.obj_pixels.data(), traj.obj_pixels.size(), 0, d.C * d.N * 2);
  CheckFinite(path, "obj_poses", traj.obj_poses.data(), traj.obj_poses.size(), 0, d.N * kPoseDim);
  return traj;
}

void ReadWindow(const TrajectoryInfo& info, int t0, int length, TrajectoryWindow& out, bool with_images) {
  const Dims& d = info.dims;
  VMPC_CHECK(length >= 2 && t0 >= 0 && t0 + length <= d.T, info.path, ": window [", t0, ", ", t0 + length,
             ") does not fit in ", d.T, " frames");
  H5::H5File f = OpenFile(info.path);
  const size_t frame = static_cast<size_t>(d.C) * d.H * d.W * 3;
  out.images.resize(with_images ? frame * length : 0);
  out.actions.resize(static_cast<size_t>(length - 1) * kActionDim);
  out.states.resize(static_cast<size_t>(length) * kStateDim);
  if (with_images) {
    std::vector<int> frames(length);
    for (int t = 0; t < length; ++t) frames[t] = t0 + t;
    bool direct = false;
    try {
      direct = ReadImageChunks(f, info.path, d, frames, out.images.data());
    } catch (const H5::Exception& e) {
      Fail(info.path, ": field 'images' cannot be read (truncated or corrupt file?): ", e.getDetailMsg());
    }
    if (!direct) ReadRows(f, info.path, FieldNamed("images"), d, t0, length, out.images.data());
  }
  ReadRows(f, info.path, FieldNamed("actions"), d, t0, length - 1, out.actions.data());
  ReadRows(f, info.path, FieldNamed("states"), d, t0, length, out.states.data());
  CheckFinite(info.path, "actions", out.actions.data(), out.actions.size(), t0, kActionDim);
  CheckFinite(info.path, "states", out.states.data(), out.states.size(), t0, kStateDim);
  out.gripper_closed.resize(length);
  ReadRows(f, info.path, FieldNamed("gripper_closed"), d, t0, length, out.gripper_closed.data());
  if (info.has_objects) {
    out.obj_pixels.resize(static_cast<size_t>(length) * d.C * d.N * 2);
    ReadRows(f, info.path, FieldNamed("obj_pixels"), d, t0, length, out.obj_pixels.data());
    CheckFinite(info.path, "obj_pixels", out.obj_pixels.data(), out.obj_pixels.size(), t0, d.C * d.N * 2);
  } else {
    out.obj_pixels.clear();
  }
}

void ReadFrames(const TrajectoryInfo& info, const std::vector<int>& frames, std::vector<std::uint8_t>& images) {
  const Dims& d = info.dims;
  for (const int t : frames)
    VMPC_CHECK(t >= 0 && t < d.T, info.path, ": frame ", t, " does not exist (", d.T, " frames)");
  H5::H5File f = OpenFile(info.path);
  const size_t frame = static_cast<size_t>(d.C) * d.H * d.W * 3;
  images.resize(frame * frames.size());
  bool direct = false;
  try {
    direct = ReadImageChunks(f, info.path, d, frames, images.data());
  } catch (const H5::Exception& e) {
    Fail(info.path, ": field 'images' cannot be read (truncated or corrupt file?): ", e.getDetailMsg());
  }
  if (!direct)
    for (size_t i = 0; i < frames.size(); ++i)
      ReadRows(f, info.path, FieldNamed("images"), d, frames[i], 1, images.data() + frame * i);
}

}  // namespace vmpc::dataset
