#pragma once

namespace herding::agents {

// Removes the shared-memory segments and ports that Fast DDS processes killed with -9 left in
// /dev/shm (`fastdds shm clean`, which only touches unused ones). A new participant that reuses
// a dead one's port otherwise cannot be reached over shared memory. Quiet; best effort.
void cleanSharedMemory();

}  // namespace herding::agents
