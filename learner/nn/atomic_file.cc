#include "learner/nn/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace evolve::nn {
namespace {

std::string Reason(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

std::string Folder(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// A temporary name no other writer uses: processes (several Slurm jobs rewriting one
// manifest) and threads writing the same path would otherwise truncate and rename each
// other's partial file.
std::string PartialName(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return path + ".partial." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
}

}  // namespace

bool AtomicWriteFile(const std::string& path, const std::string& bytes, std::string* error) {
  const std::string partial = PartialName(path);
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = Reason("cannot create", partial);
    return false;
  }
  auto fail = [&](const std::string& message) {
    *error = message;
    ::close(fd);
    ::unlink(partial.c_str());
    return false;
  };
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return fail(Reason("write failed for", partial) + " (" + std::to_string(done) + " of " +
                            std::to_string(bytes.size()) + " bytes written)");
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) return fail(Reason("fsync failed for", partial));
  if (::close(fd) != 0) {
    *error = Reason("close failed for", partial);
    ::unlink(partial.c_str());
    return false;
  }
  if (::rename(partial.c_str(), path.c_str()) != 0) {
    *error = Reason("cannot rename " + partial + " to", path);
    ::unlink(partial.c_str());
    return false;
  }
  const int dir = ::open(Folder(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {  // a folder that cannot be opened for fsync still has the renamed file
    ::fsync(dir);
    ::close(dir);
  }
  return true;
}

}  // namespace evolve::nn
