// A local control socket for a program's operator commands (scripts, foot pedals): a UNIX stream socket that
// only its owner can use, one command per line, one answer line per command.
//
//   ControlSocket s;
//   if (!s.open("/run/user/1000/coop/control.sock", why)) ...
//   loop { ControlLine l; while (s.poll(l, 100)) s.answer(l.client, handle(l.text)); }
//
// Who may connect: the socket file is created with mode 0600 in a directory that must belong to the user and
// that nobody else can write to (otherwise open() refuses: someone else could replace the socket), and each
// connection's peer must be the same user (SO_PEERCRED); others are closed at once and counted. Not for the
// real-time thread: it makes system calls (the console thread calls it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace coop::posix {

/// One command line from a client (without the line end).
struct ControlLine {
  int client = -1;
  std::string text;
};

class ControlSocket {
 public:
  static constexpr int kMaxClients = 8;
  static constexpr std::size_t kMaxLine = 256;  ///< longer lines are answered "error: line too long"

  ControlSocket() = default;
  ~ControlSocket() { close(); }
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  /// Create and listen at `path` (file comment). false with the reason; a stale socket file of ours at `path`
  /// is replaced, anything else there is refused.
  [[nodiscard]] bool open(const std::string& path, std::string& why);
  /// Wait up to timeout_ms for the next complete line from any client (accepting new clients meanwhile);
  /// false when none arrived.
  [[nodiscard]] bool poll(ControlLine& line, int timeout_ms);
  /// Send `text` and a line end to `client`; false when it has gone.
  bool answer(int client, const std::string& text);
  /// Close every connection and remove the socket file.
  void close() noexcept;

  [[nodiscard]] std::uint64_t refused_peers() const noexcept { return refused_peers_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  struct Client {
    int fd = -1;
    std::string pending;
  };
  bool take_line(ControlLine& line);
  void accept_clients();
  void drop(int index) noexcept;

  int listen_fd_ = -1;
  std::string path_;
  Client clients_[kMaxClients];
  std::uint64_t refused_peers_ = 0;
};

/// The other end: a script's connection to a program's control socket (one command, one answer line).
class ControlClient {
 public:
  ControlClient() = default;
  ~ControlClient() { close(); }
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  /// Connect to `path`; false with the reason (no such socket yet, refused, ...).
  [[nodiscard]] bool connect(const std::string& path, std::string& why);
  /// Send `command` and a line end, wait up to timeout_ms for the answer line (without its line end). false
  /// with the reason when the program has gone or did not answer in time; the connection is then closed.
  [[nodiscard]] bool ask(const std::string& command, std::string& answer, int timeout_ms, std::string& why);
  [[nodiscard]] bool connected() const noexcept { return fd_ >= 0; }
  void close() noexcept;

 private:
  int fd_ = -1;
  std::string pending_;
};

}  // namespace coop::posix
