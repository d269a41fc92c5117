#include "process/run_to_end.hpp"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>

#include "process/spawn.hpp"

namespace qvsim::process {
namespace {

/// Reads both descriptors until both reach EOF (reading one at a time could deadlock: a child
/// blocked on a full stderr pipe never closes its stdout), then closes them.
void drain(int out_fd, int err_fd, std::string& out, std::string& err) {
  std::array<pollfd, 2> fds{pollfd{out_fd, POLLIN, 0}, pollfd{err_fd, POLLIN, 0}};
  std::array<std::string*, 2> sinks{&out, &err};
  int open = 2;
  std::array<char, 4096> buffer{};
  while (open > 0) {
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) {
        continue;
      }
      break;
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) {
        continue;
      }
      const ssize_t n = ::read(fds[i].fd, buffer.data(), buffer.size());
      if (n > 0) {
        sinks[i]->append(buffer.data(), static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (const pollfd& p : fds) {
    if (p.fd >= 0) {
      ::close(p.fd);
    }
  }
}

}  // namespace

Finished run_to_end(const Tool& tool) {
  const Spawned child = spawn(SpawnSpec{.program = tool.program,
                                        .args = tool.args,
                                        .search_path = tool.search_path,
                                        .capture = tool.output == Output::capture});
  Finished result;
  if (tool.output == Output::capture) {
    drain(child.out_fd, child.err_fd, result.out, result.err);
  }
  int status = 0;
  while (::waitpid(child.pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = exit_code_of(status);
  return result;
}

}  // namespace qvsim::process
