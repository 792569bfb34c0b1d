#pragma once
/// Files written so that a crash never leaves a half file under its final name:
/// content goes to a hidden temporary beside the target and is renamed over it
/// once complete (rename is atomic within one file system).
///
///   vmpc::AtomicFile out("runs/a/config.toml");
///   WriteStuff(out.temp_path());
///   out.Commit();                   // without Commit the temporary is removed
#include <string>

namespace vmpc {

/// A temporary file beside `path`; Commit() renames it onto `path`.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Where to write: `<dir>/.<name>.partial-<pid>`.
  const std::string& temp_path() const { return temp_path_; }
  const std::string& path() const { return path_; }
  /// Flushes the temporary to disk and renames it onto path().
  void Commit();

 private:
  std::string path_;
  std::string temp_path_;
  bool committed_ = false;
};

/// True for names that AtomicFile uses for temporaries (".*.partial-*").
bool IsPartialName(const std::string& file_name);

/// Writes text atomically.  @throws vmpc::Error naming the path on failure.
void WriteTextFile(const std::string& path, const std::string& text);

/// Reads a whole text file.  @throws vmpc::Error naming the path if unreadable.
std::string ReadTextFile(const std::string& path);

/// Creates a directory and its parents.  @throws vmpc::Error naming the path.
void MakeDirs(const std::string& path);

/// A lock on an output directory, held for the life of the object, so that
/// two runs never write into one directory at once (flock on
/// `<dir>/.vmpc.lock`; the kernel releases it when the process ends, kill -9
/// included).  Shared locks are for writers that may run side by side
/// (collect's shards); an exclusive one excludes every other holder.
///
///   const vmpc::DirLock lock(out_dir, "train-predictor");
class DirLock {
 public:
  enum class Mode { kExclusive, kShared };
  /// Creates `dir` if needed.  @throws vmpc::Error naming the directory and
  /// the pid of the run that holds it.
  DirLock(const std::string& dir, const std::string& what, Mode mode = Mode::kExclusive);
  /// Left by an exception (a refused run) while the directory holds nothing
  /// but the lock and the effective config, an exclusive lock removes the
  /// directories it created: a refused run leaves no `--out` behind.  Any
  /// other file keeps the directory and everything in it.
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  void RemoveIfRefused() noexcept;
  int fd_ = -1;
  std::string dir_;
  std::string created_;  ///< the topmost directory this lock created, or empty
  int uncaught_ = 0;     ///< std::uncaught_exceptions() at construction
};

/// Removes `dir`'s AtomicFile temporaries whose process is gone (left by a
/// kill or a full disk; never those of a live process).
void RemoveStalePartials(const std::string& dir);

}  // namespace vmpc
