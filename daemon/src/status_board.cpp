#include "licd/daemon/status_board.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

namespace licd::daemon {
namespace {

constexpr std::size_t kMaxDatagram = 65536;
constexpr mode_t kStatusSocketMode = 0660;  // the service and its group (operators' `licd status`)

bool make_address(const std::string& path, sockaddr_un& addr, std::string& error) {
  std::memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    error = "status socket path \"" + path + "\" must be 1.." + std::to_string(sizeof addr.sun_path - 1) +
            " characters";
    return false;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  return true;
}

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

}  // namespace

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

void StatusBoard::add_counter(const std::string& group, const std::string& name,
                              const std::atomic<std::uint64_t>* value) {
  std::lock_guard lock(mutex_);
  entries_.push_back({group, name, [value] { return std::to_string(value->load(std::memory_order_relaxed)); }});
}

void StatusBoard::add_number(const std::string& group, const std::string& name, std::function<double()> value) {
  std::lock_guard lock(mutex_);
  entries_.push_back({group, name, [value = std::move(value)] {
                        const double v = value();
                        if (!std::isfinite(v)) return std::string("null");
                        char buffer[32];
                        std::snprintf(buffer, sizeof buffer, "%.9g", v);
                        return std::string(buffer);
                      }});
}

void StatusBoard::add_text(const std::string& group, const std::string& name,
                           std::function<std::string()> value) {
  std::lock_guard lock(mutex_);
  entries_.push_back({group, name, [value = std::move(value)] { return json_quote(value()); }});
}

std::string StatusBoard::to_json() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::vector<const Entry*>> groups;  // sorted, stable output
  for (const Entry& e : entries_) groups[e.group].push_back(&e);
  std::string out = "{";
  bool first_group = true;
  for (const auto& [group, entries] : groups) {
    if (!first_group) out.push_back(',');
    out.append(json_quote(group));
    out.append(":{");
    first_group = false;
    bool first = true;
    for (const Entry* e : entries) {
      if (!first) out.push_back(',');
      out.append(json_quote(e->name));
      out.push_back(':');
      out.append(e->render());
      first = false;
    }
    out += "}";
  }
  return out + "}";
}

std::unique_ptr<StatusServer> StatusServer::open(const std::string& path, std::function<std::string()> render,
                                                 std::string& error) {
  sockaddr_un addr;
  error.clear();
  if (!make_address(path, addr, error)) return nullptr;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    error = errno_text("status socket");
    return nullptr;
  }
  // Bound under a temporary name, given its mode, then renamed into place: the socket never
  // exists at `path` with the mode the caller's umask would give it (000: anyone could query).
  const std::string temporary = path + ".new";
  sockaddr_un temporary_addr;
  if (!make_address(temporary, temporary_addr, error)) {
    ::close(fd);
    return nullptr;
  }
  ::unlink(temporary.c_str());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&temporary_addr), sizeof temporary_addr) != 0) {
    error = errno_text("status socket " + temporary + ": bind");
    ::close(fd);
    return nullptr;
  }
  struct stat st {};
  if (::chmod(temporary.c_str(), kStatusSocketMode) != 0) {
    error = errno_text("status socket " + temporary + ": chmod");
  } else if (::lstat(path.c_str(), &st) == 0 && !S_ISSOCK(st.st_mode)) {  // never replace another file
    error = "status socket " + path + ": exists and is not a socket";
  } else if (::rename(temporary.c_str(), path.c_str()) != 0) {
    error = errno_text("status socket " + path + ": rename");
  }
  if (!error.empty()) {
    ::unlink(temporary.c_str());
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<StatusServer>(new StatusServer(fd, path, std::move(render)));
}

StatusServer::~StatusServer() {
  ::close(fd_);
  ::unlink(path_.c_str());
}

int StatusServer::serve(int timeout_ms) {
  pollfd pfd{fd_, POLLIN, 0};
  if (::poll(&pfd, 1, timeout_ms) <= 0) return 0;
  int answered = 0;
  for (;;) {
    char request[256];
    sockaddr_un peer{};
    socklen_t peer_len = sizeof peer;
    const ssize_t n = ::recvfrom(fd_, request, sizeof request, 0, reinterpret_cast<sockaddr*>(&peer), &peer_len);
    if (n < 0) return answered;  // EAGAIN: drained
    ++requests_;
    if (peer_len <= sizeof(sa_family_t)) continue;  // unnamed sender: nowhere to answer
    const std::string reply = render_();
    ::sendto(fd_, reply.data(), std::min(reply.size(), kMaxDatagram), MSG_DONTWAIT,
             reinterpret_cast<const sockaddr*>(&peer), peer_len);
    ++answered;
  }
}

std::optional<std::string> query_status(const std::string& path, int timeout_ms, std::string& error) {
  sockaddr_un addr;
  if (!make_address(path, addr, error)) return std::nullopt;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = errno_text("socket");
    return std::nullopt;
  }
  // Autobind to an abstract address so that the daemon can answer.
  sockaddr_un self{};
  self.sun_family = AF_UNIX;
  std::optional<std::string> result;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&self), sizeof(sa_family_t)) != 0) {
    error = errno_text("bind");
  } else if (::sendto(fd, "status", 6, 0, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    error = errno_text("cannot reach licd at " + path);
  } else {
    pollfd pfd{fd, POLLIN, 0};
    if (::poll(&pfd, 1, timeout_ms) <= 0) {
      error = "no answer from licd at " + path + " within " + std::to_string(timeout_ms) + " ms";
    } else {
      std::string buffer(kMaxDatagram, '\0');
      const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
      if (n < 0) {
        error = errno_text("recv");
      } else {
        buffer.resize(static_cast<std::size_t>(n));
        result = std::move(buffer);
      }
    }
  }
  ::close(fd);
  return result;
}

}  // namespace licd::daemon
