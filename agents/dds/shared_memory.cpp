#include "agents/dds/shared_memory.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace herding::agents {

void cleanSharedMemory() {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execlp("fastdds", "fastdds", "shm", "clean", static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid > 0) waitpid(pid, nullptr, 0);
}

}  // namespace herding::agents
