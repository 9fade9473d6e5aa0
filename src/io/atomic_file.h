// A file written to a temporary in the same folder and renamed into place on Commit(),
// so that readers never see half a file; without Commit() the temporary is removed.
#ifndef TTC_SRC_IO_ATOMIC_FILE_H_
#define TTC_SRC_IO_ATOMIC_FILE_H_

#include <fstream>
#include <string>

namespace ttc {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return stream_; }
  // Flushes, checks for write errors and renames; throws std::runtime_error on failure.
  void Commit();

 private:
  std::string path_, temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace ttc

#endif  // TTC_SRC_IO_ATOMIC_FILE_H_
