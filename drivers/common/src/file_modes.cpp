#include "licd/drivers/common/file_modes.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace licd {
namespace {

[[noreturn]] void fail(const char* what, const std::filesystem::path& path) {
  throw std::filesystem::filesystem_error(what, path, std::error_code(errno, std::generic_category()));
}

}  // namespace

void create_directories_with_mode(const std::filesystem::path& dir, mode_t mode) {
  if (dir.empty()) return;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return;
  const std::filesystem::path parent = dir.parent_path();
  if (!parent.empty() && parent != dir) create_directories_with_mode(parent, mode);
  if (::mkdir(dir.c_str(), mode) != 0) {
    if (errno == EEXIST && std::filesystem::is_directory(dir, ec)) return;  // raced or "dir/."
    fail("cannot create directory", dir);
  }
  if (::chmod(dir.c_str(), mode) != 0) fail("cannot set the mode of", dir);  // mkdir applied the umask
}

void create_file_with_mode(const std::filesystem::path& file, mode_t mode) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOCTTY, mode);
  if (fd < 0) fail("cannot create", file);
  if (::fchmod(fd, mode) != 0) {  // open applied the umask; an existing file kept its mode
    const int saved = errno;
    ::close(fd);
    errno = saved;
    fail("cannot set the mode of", file);
  }
  ::close(fd);
}

}  // namespace licd
