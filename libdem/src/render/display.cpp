// XDisplay: an X display for Debian's VTK, which renders through GLX only (see render.h).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <X11/Xlib.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "grains/render/render.h"

namespace grains::render {

namespace {

// The display `name` opened, when it has the GLX extension (an ssh-forwarded display may
// lack it, and VTK would then fail deep inside its window creation); else null. The caller
// keeps it open while VTK draws: an X server started without -noreset (xvfb-run's, a bare
// `Xvfb :N`) resets when its last client leaves, and a connection VTK opens during that
// reset fails ("bad X server connection ... Aborting").
Display* probe(const char* name) {
  if (!name || !*name) return nullptr;
  Display* d = XOpenDisplay(name);
  if (!d) return nullptr;
  int op = 0, ev = 0, err = 0;
  if (XQueryExtension(d, "GLX", &op, &ev, &err) != 0) return d;
  XCloseDisplay(d);
  return nullptr;
}

std::string find_xvfb() {
  if (const char* e = std::getenv("GRAINS_XVFB"); e && *e) return e;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/Xvfb";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  // Only the end: Xvfb's startup chatter (xkbcomp warnings) comes first.
  return s.size() > 600 ? "..." + s.substr(s.size() - 600) : s;
}

}  // namespace

XDisplay::XDisplay() {
  if (const char* d = std::getenv("DISPLAY")) old_display_ = d;
  if (old_display_)
    if (Display* d = probe(old_display_->c_str())) {
      held_ = d;
      name_ = *old_display_;
      return;
    }
  const std::string xvfb = find_xvfb();
  if (xvfb.empty())
    throw std::runtime_error(std::string(old_display_ ? "the X display '" + *old_display_ + "' cannot be opened or has no GLX"
                                                      : "no X display ($DISPLAY is not set)") +
                             " and Xvfb is not installed (apt-get install xvfb, or set $GRAINS_XVFB)");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  char errlog[] = "/tmp/grains-xvfb-XXXXXX";
  const int errfd = ::mkstemp(errlog);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fds[1], 3);  // -displayfd 3: not close-on-exec after dup2
    const int devnull = ::open("/dev/null", O_RDWR);
    ::dup2(devnull, 0);
    ::dup2(devnull, 1);
    if (errfd >= 0) ::dup2(errfd, 2);
    // A private server: no TCP, a screen larger than any picture we make (the window may
    // not exceed it), 24-bit colour for the PNG, GLX for VTK (Mesa's llvmpipe).
    const char* argv[] = {xvfb.c_str(), "-displayfd", "3", "-screen", "0", "4096x4096x24",
                          "-nolisten", "tcp", "-noreset", "+extension", "GLX", nullptr};
    ::execv(xvfb.c_str(), const_cast<char* const*>(argv));
    ::_exit(127);
  }
  ::close(fds[1]);
  pid_ = pid;
  // Xvfb writes the display number it chose once it accepts connections.
  std::string num;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool done = false;
  while (!done) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    char buf[32];
    const ssize_t k = ::read(fds[0], buf, sizeof buf);
    if (k <= 0) break;  // EOF: Xvfb exited
    num.append(buf, static_cast<std::size_t>(k));
    if (num.find('\n') != std::string::npos) done = true;
  }
  ::close(fds[0]);
  if (errfd >= 0) ::close(errfd);
  const std::string log = slurp(errlog);
  ::unlink(errlog);
  while (!num.empty() && (num.back() == '\n' || num.back() == '\r')) num.pop_back();
  if (!done || num.empty() || num.find_first_not_of("0123456789") != std::string::npos) {
    ::kill(pid_, SIGTERM);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
    throw std::runtime_error(xvfb + " did not start" + (log.empty() ? std::string() : ": " + log));
  }
  name_ = ":" + num;
  ::setenv("DISPLAY", name_.c_str(), 1);
}

XDisplay::~XDisplay() {
  if (held_) XCloseDisplay(static_cast<Display*>(held_));
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  int st = 0;
  while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
  }
  if (old_display_)
    ::setenv("DISPLAY", old_display_->c_str(), 1);
  else
    ::unsetenv("DISPLAY");
}

}  // namespace grains::render
