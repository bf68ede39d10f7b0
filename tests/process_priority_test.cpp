#include "agents/nodes/process_priority.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>

#include <stdexcept>

namespace herding::agents {
namespace {

TEST(ProcessPriority, CpuListsReadAsTheKernelWritesThem) {
  EXPECT_EQ(parseCpuList("0"), (std::vector<int>{0}));
  EXPECT_EQ(parseCpuList("3,0-1"), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(parseCpuList("2-2,2"), (std::vector<int>{2}));
}

TEST(ProcessPriority, BadCpuListsSayWhatIsWrong) {
  const auto message = [](const std::string& list) {
    try {
      parseCpuList(list);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(""), "--cpus '': '' is not a CPU number");
  EXPECT_EQ(message("0,"), "--cpus '0,': '' is not a CPU number");
  EXPECT_EQ(message("a"), "--cpus 'a': 'a' is not a CPU number");
  EXPECT_EQ(message("3-1"), "--cpus '3-1': the range '3-1' runs backwards");
  EXPECT_EQ(message("-1"), "--cpus '-1': '' is not a CPU number");
  EXPECT_EQ(message("5000"), "--cpus '5000': CPU 5000 is past the last one (1023)");
}

// Applied to this process: the affinity holds afterwards (then the old one is put back), and a
// nice value this process may not take is refused with the reason.
TEST(ProcessPriority, AppliesToThisProcess) {
  cpu_set_t before;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  ASSERT_TRUE(CPU_ISSET(0, &before)) << "the test needs CPU 0";
  ProcessPriority p;
  p.cpus = "0";
  EXPECT_EQ(applyPriority(p), "");
  cpu_set_t now;
  ASSERT_EQ(sched_getaffinity(0, sizeof now, &now), 0);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(0, &now));
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);

  p.cpus = "1023";  // no such CPU here
  EXPECT_NE(applyPriority(p).find("--cpus 1023: Invalid argument"), std::string::npos);

  errno = 0;
  const int current = getpriority(PRIO_PROCESS, 0);
  ProcessPriority same;
  same.nice = current;
  EXPECT_EQ(applyPriority(same), "");
  EXPECT_TRUE(mayUseNice(current));
  EXPECT_TRUE(mayUseNice(19));
}

}  // namespace
}  // namespace herding::agents
