// The local control socket (coop/platform/posix/control_socket.hpp): owner-only, one line per command, one
// answer per line, in order.
#include <CppUTest/TestHarness.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "coop/platform/posix/control_socket.hpp"

#include "temp_dir.hpp"

using coop::posix::ControlLine;
using coop::posix::ControlSocket;

namespace {

using coop::test::TempDir;


int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  CHECK(::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0);
  return fd;
}

void send_text(int fd, const char* text) { CHECK(::send(fd, text, std::strlen(text), 0) == ssize_t(std::strlen(text))); }

std::string receive_line(int fd) {
  std::string s;
  char c = 0;
  while (::recv(fd, &c, 1, 0) == 1 && c != '\n') s += c;
  return s;
}

ControlLine next_line(ControlSocket& s) {
  ControlLine l;
  for (int i = 0; i < 100; ++i) {
    if (s.poll(l, 10)) return l;
  }
  FAIL("no line within 1 s");
  return l;
}

}  // namespace

TEST_GROUP(ControlSocket){};

TEST(ControlSocket, LinesArriveInOrderAndEachGetsItsAnswer) {
  TempDir d("coop-ctl");
  const std::string path = d.path + "/control.sock";
  ControlSocket s;
  std::string why;
  CHECK(s.open(path, why));
  struct stat st {};
  CHECK(::lstat(path.c_str(), &st) == 0);
  CHECK(S_ISSOCK(st.st_mode));
  CHECK_EQUAL(0600, int(st.st_mode & 0777));
  const int c = connect_to(path);
  send_text(c, "demonstrate\nstatus\r\nsto");  // two lines and the start of a third
  ControlLine l = next_line(s);
  STRCMP_EQUAL("demonstrate", l.text.c_str());
  CHECK(s.answer(l.client, "ok demonstrate"));
  l = next_line(s);
  STRCMP_EQUAL("status", l.text.c_str());
  CHECK(s.answer(l.client, "ok idle"));
  CHECK_FALSE(s.poll(l, 20));  // "sto" is not a line yet
  send_text(c, "p\n");
  l = next_line(s);
  STRCMP_EQUAL("stop", l.text.c_str());
  STRCMP_EQUAL("ok demonstrate", receive_line(c).c_str());
  STRCMP_EQUAL("ok idle", receive_line(c).c_str());
  ::close(c);
  s.close();
  CHECK(::lstat(path.c_str(), &st) != 0);  // the socket file is gone
}

TEST(ControlSocket, ALineTooLongIsRefusedAndTheClientDropped) {
  TempDir d("coop-ctl");
  ControlSocket s;
  std::string why;
  CHECK(s.open(d.path + "/control.sock", why));
  const int c = connect_to(d.path + "/control.sock");
  const std::string flood(ControlSocket::kMaxLine + 10, 'x');
  send_text(c, flood.c_str());
  ControlLine l;
  for (int i = 0; i < 20; ++i) CHECK_FALSE(s.poll(l, 5));
  STRCMP_EQUAL("error: line too long", receive_line(c).c_str());
  ::close(c);
}

TEST(ControlSocket, ADirectoryOthersCanWriteOrSomethingElseAtThePathIsRefused) {
  TempDir d("coop-ctl");
  ControlSocket s;
  std::string why;
  CHECK(::chmod(d.path.c_str(), 0777) == 0);
  CHECK_FALSE(s.open(d.path + "/control.sock", why));
  CHECK(why.find("nobody else can write") != std::string::npos);
  CHECK(::chmod(d.path.c_str(), 0700) == 0);
  const std::string file = d.path + "/control.sock";
  CHECK(std::system(("touch '" + file + "'").c_str()) == 0);
  CHECK_FALSE(s.open(file, why));
  CHECK(why.find("is not a socket") != std::string::npos);
  CHECK_FALSE(s.open(d.path + "/missing/control.sock", why));
  // a stale socket file of an earlier run (bound, never removed: a crash) is replaced
  CHECK(::unlink(file.c_str()) == 0);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, file.c_str(), sizeof a.sun_path - 1);
  CHECK(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0);
  ::close(fd);
  struct stat st {};
  CHECK(::lstat(file.c_str(), &st) == 0 && S_ISSOCK(st.st_mode));
  CHECK(s.open(file, why));
  const int c = connect_to(file);  // the new socket listens there
  ::close(c);
}

TEST(ControlSocket, TheClientGetsEachAnswerAndSaysWhenTheProgramIsGoneOrSilent) {
  TempDir d("coop-ctl");
  const std::string path = d.path + "/control.sock";
  coop::posix::ControlClient client;
  std::string why, answer;
  CHECK(!client.connect(path, why));  // nobody listens yet
  CHECK(why.find("connect") != std::string::npos);
  ControlSocket s;
  CHECK(s.open(path, why));
  CHECK(client.connect(path, why));
  std::thread server([&] {
    for (int answered = 0; answered < 2;) {
      ControlLine l;
      if (!s.poll(l, 10)) continue;
      if (l.text == "status") s.answer(l.client, "ok status: ready");
      if (l.text == "save") s.answer(l.client, "ok save x");
      ++answered;  // "silent" gets no answer
    }
  });
  CHECK(client.ask("status", answer, 1000, why));
  STRCMP_EQUAL("ok status: ready", answer.c_str());
  CHECK(!client.ask("silent", answer, 100, why));  // no answer in time: the connection is closed
  CHECK(why.find("no answer to 'silent'") != std::string::npos);
  CHECK(!client.connected());
  server.join();
  CHECK(client.connect(path, why));
  s.close();  // the program has gone
  CHECK(!client.ask("save", answer, 500, why));
  CHECK(!client.connected());
}
