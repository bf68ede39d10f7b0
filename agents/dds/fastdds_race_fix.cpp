// Serialises SecurityManager::match_builtin_endpoints and match_builtin_key_exchange_endpoints of
// Fast DDS 2.9.0-2.9.1, which fill a SecurityManager's shared temporary proxy data without a lock
// from whichever receive thread heard a peer; two peers matched at once can leave a handshake
// endpoint with the wrong GUID or locators, and that handshake never completes (eProsima/Fast-DDS
// PR 3362 fixed it in 2.9.2 and 2.10.0; docs/security.md, "Why secured handshakes get stuck").
//
// The contract: this executable defines the two mangled member functions itself, exports them
// (agents/dds/fastdds_race_fix.list, -Wl,--dynamic-list), so the library's own calls bind to these
// copies; each takes a mutex of its SecurityManager (`this`) and calls the library's function.
// One mutex per instance, not per process: a matching call can take over a second, and one
// participant's must not hold every other participant's discovery. Built only for 2.9.0-2.9.1
// (agents/CMakeLists.txt), whose member functions have exactly these signatures.
#include <fastrtps/config.h>

#if !(FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9 && FASTRTPS_VERSION_MICRO <= 1)
#error "fastdds_race_fix.cpp is for Fast DDS 2.9.0-2.9.1 only (agents/CMakeLists.txt decides)"
#endif

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

namespace {

constexpr const char* kMatchBuiltin =
    "_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE";
constexpr const char* kMatchKeyExchange =
    "_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_"
    "20ParticipantProxyDataE";

using Member = void (*)(void* self, const void* participant_data);

// The library's own definition, found after this executable in the lookup order.
Member library(const char* name) {
  void* f = dlvsym(RTLD_NEXT, name, "CODEABI_1.0");
  if (f == nullptr) f = dlsym(RTLD_NEXT, name);
  if (f == nullptr) {
    std::fprintf(stderr,
                 "herding: the Fast DDS library has no %s, which agents/dds/fastdds_race_fix.cpp wraps (built for "
                 "Fast DDS 2.9.0-2.9.1; the library loaded is another): aborting\n",
                 name);
    std::abort();
  }
  return reinterpret_cast<Member>(f);
}

// Each function fills its own temporaries, so each has its own mutex.
struct InstanceLocks {
  std::mutex builtin;
  std::mutex key_exchange;
};

// The locks of one SecurityManager. Entries are never erased (one per participant ever made, and
// a later participant at the same address shares its predecessor's, harmlessly); the map is never
// destroyed, so a middleware thread still matching at exit finds it.
InstanceLocks& locksOf(const void* self) {
  static std::mutex lookup;
  static auto* instances = new std::map<const void*, InstanceLocks>;
  std::lock_guard<std::mutex> lock(lookup);
  return (*instances)[self];
}

}  // namespace

extern "C" {

// The mangled names are the point: these definitions interpose the library's own symbols.
// NOLINTNEXTLINE(bugprone-reserved-identifier)
void _ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE(
    void* self, const void* participant_data) {
  static const Member next = library(kMatchBuiltin);
  std::lock_guard<std::mutex> lock(locksOf(self).builtin);
  next(self, participant_data);
}

// NOLINTNEXTLINE(bugprone-reserved-identifier)
void _ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE(
    void* self, const void* participant_data) {
  static const Member next = library(kMatchKeyExchange);
  std::lock_guard<std::mutex> lock(locksOf(self).key_exchange);
  next(self, participant_data);
}

}  // extern "C"
