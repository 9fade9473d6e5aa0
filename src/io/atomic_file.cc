#include "src/io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace ttc {

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)),
      temporary_(path_ + ".tmp." + std::to_string(::getpid())),
      stream_(temporary_, std::ios::out | std::ios::trunc) {
  if (!stream_)
    throw std::runtime_error("cannot write " + path_ + " (cannot create " + temporary_ +
                             ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::remove(temporary_.c_str());
  }
}

void AtomicFile::Commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok || std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    std::remove(temporary_.c_str());
    throw std::runtime_error("failed to write " + path_);
  }
  committed_ = true;
}

}  // namespace ttc
