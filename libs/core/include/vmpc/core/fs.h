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

}  // namespace vmpc
