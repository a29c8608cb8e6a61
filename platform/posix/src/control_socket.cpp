// The local control socket (control_socket.hpp).
#include "coop/platform/posix/control_socket.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

namespace coop::posix {

namespace {

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

/// The UNIX socket address of `path`; false with the reason when it cannot hold it.
bool unix_address(const std::string& path, sockaddr_un& address, std::string& why) {
  address = sockaddr_un{};
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    why = "the socket path must have 1.." + std::to_string(sizeof address.sun_path - 1) + " characters";
    return false;
  }
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return true;
}

}  // namespace

bool ControlSocket::open(const std::string& path, std::string& why) {
  close();
  sockaddr_un address;
  if (!unix_address(path, address, why)) return false;
  const std::string dir = directory_of(path);
  struct stat ds {};
  if (::stat(dir.c_str(), &ds) != 0) {
    why = errno_text(("the socket's directory " + dir).c_str());
    return false;
  }
  if (!S_ISDIR(ds.st_mode) || ds.st_uid != ::geteuid() || (ds.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    why = "the socket's directory " + dir + " must be a directory of this user that nobody else can write to";
    return false;
  }
  struct stat fs {};
  if (::lstat(path.c_str(), &fs) == 0) {
    if (!S_ISSOCK(fs.st_mode) || fs.st_uid != ::geteuid()) {
      why = path + " exists and is not a socket of this user";
      return false;
    }
    (void)::unlink(path.c_str());  // a stale socket of an earlier run
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    why = errno_text("socket");
    return false;
  }
  const mode_t old_mask = ::umask(0177);  // the file is created 0600
  const int bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  ::umask(old_mask);
  if (bound != 0 || ::chmod(path.c_str(), 0600) != 0 || ::listen(fd, kMaxClients) != 0) {
    why = errno_text(("bind/listen " + path).c_str());
    ::close(fd);
    return false;
  }
  listen_fd_ = fd;
  path_ = path;
  return true;
}

void ControlSocket::accept_clients() {
  while (true) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    ucred peer{};
    socklen_t size = sizeof peer;
    const bool same_user = ::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &peer, &size) == 0 && peer.uid == ::geteuid();
    int slot = -1;
    for (int i = 0; i < kMaxClients && slot < 0; ++i) slot = clients_[i].fd < 0 ? i : -1;
    if (!same_user || slot < 0) {
      if (!same_user) ++refused_peers_;
      ::close(fd);
      continue;
    }
    clients_[slot].fd = fd;
    clients_[slot].pending.clear();
  }
}

bool ControlSocket::take_line(ControlLine& line) {
  for (int i = 0; i < kMaxClients; ++i) {
    Client& c = clients_[i];
    if (c.fd < 0) continue;
    const std::size_t end = c.pending.find('\n');
    if (end == std::string::npos) {
      if (c.pending.size() > kMaxLine) {
        answer(c.fd, "error: line too long");
        drop(i);
      }
      continue;
    }
    line.client = c.fd;
    line.text = c.pending.substr(0, end);
    if (!line.text.empty() && line.text.back() == '\r') line.text.pop_back();
    c.pending.erase(0, end + 1);
    return true;
  }
  return false;
}

bool ControlSocket::poll(ControlLine& line, int timeout_ms) {
  if (listen_fd_ < 0) return false;
  if (take_line(line)) return true;
  pollfd fds[kMaxClients + 1];
  int n = 0;
  fds[n++] = pollfd{listen_fd_, POLLIN, 0};
  int index[kMaxClients + 1];
  for (int i = 0; i < kMaxClients; ++i) {
    if (clients_[i].fd >= 0) {
      index[n] = i;
      fds[n++] = pollfd{clients_[i].fd, POLLIN, 0};
    }
  }
  if (::poll(fds, nfds_t(n), timeout_ms) <= 0) return false;
  if (fds[0].revents & POLLIN) accept_clients();
  for (int k = 1; k < n; ++k) {
    if ((fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    Client& c = clients_[index[k]];
    char buf[512];
    const ssize_t got = ::read(c.fd, buf, sizeof buf);
    if (got <= 0) {
      if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      drop(index[k]);
      continue;
    }
    c.pending.append(buf, std::size_t(got));
  }
  return take_line(line);
}

bool ControlSocket::answer(int client, const std::string& text) {
  const std::string out = text + "\n";
  std::size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::send(client, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    sent += std::size_t(n);
  }
  return true;
}

void ControlSocket::drop(int index) noexcept {
  if (clients_[index].fd >= 0) ::close(clients_[index].fd);
  clients_[index].fd = -1;
  clients_[index].pending.clear();
}

void ControlSocket::close() noexcept {
  for (int i = 0; i < kMaxClients; ++i) drop(i);
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    (void)::unlink(path_.c_str());
  }
  path_.clear();
}

bool ControlClient::connect(const std::string& path, std::string& why) {
  close();
  sockaddr_un address;
  if (!unix_address(path, address, why)) return false;
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    why = errno_text("socket");
    return false;
  }
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    why = errno_text(("connect " + path).c_str());
    close();
    return false;
  }
  pending_.clear();
  return true;
}

bool ControlClient::ask(const std::string& command, std::string& answer, int timeout_ms, std::string& why) {
  if (fd_ < 0) {
    why = "not connected";
    return false;
  }
  const std::string line = command + "\n";
  for (std::size_t sent = 0; sent < line.size();) {
    const ssize_t n = ::send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      why = errno_text("send");
      close();
      return false;
    }
    sent += std::size_t(n);
  }
  for (int waited = 0;;) {
    const std::size_t end = pending_.find('\n');
    if (end != std::string::npos) {
      answer = pending_.substr(0, end);
      pending_.erase(0, end + 1);
      return true;
    }
    if (waited >= timeout_ms) {
      why = "no answer to '" + command + "' within " + std::to_string(timeout_ms) + " ms";
      close();
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 10);
    if (r < 0 && errno != EINTR) {
      why = errno_text("poll");
      close();
      return false;
    }
    if (r <= 0) {
      waited += 10;
      continue;
    }
    char buf[512];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      why = n == 0 ? std::string("the program closed the connection") : errno_text("recv");
      close();
      return false;
    }
    pending_.append(buf, std::size_t(n));
  }
}

void ControlClient::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  pending_.clear();
}

}  // namespace coop::posix
