// run_as_background_thread: a thread a SCHED_FIFO runtime starts inherits SCHED_FIFO; the
// background ones drop to the normal policy, and the runtime's own thread keeps its own.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <thread>

#include "tnr/localisation/background_thread.hpp"

namespace {

int policy_of_this_thread() {
  int policy = -1;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &policy, &p);
  return policy;
}

TEST(BackgroundThread, AThreadStartedUnderFifoDropsToTheNormalPolicyAndTheRuntimeKeepsFifo) {
  sched_param rt{};
  rt.sched_priority = 1;
  int old_policy = SCHED_OTHER;
  sched_param old{};
  pthread_getschedparam(pthread_self(), &old_policy, &old);
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt) != 0)
    GTEST_SKIP() << "SCHED_FIFO refused here (needs CAP_SYS_NICE or an RLIMIT_RTPRIO)";
  int inherited = -1, background = -1;
  std::thread t([&] {
    inherited = policy_of_this_thread();
    tnr::loc::run_as_background_thread();
    background = policy_of_this_thread();
  });
  t.join();
  const int runtime = policy_of_this_thread();
  pthread_setschedparam(pthread_self(), old_policy, &old);
  EXPECT_EQ(inherited, SCHED_FIFO);
  EXPECT_EQ(background, SCHED_OTHER);
  EXPECT_EQ(runtime, SCHED_FIFO);
}

TEST(BackgroundThread, UnderTheNormalPolicyItChangesNothing) {
  if (policy_of_this_thread() != SCHED_OTHER) GTEST_SKIP() << "the suite itself runs under a real-time policy";
  tnr::loc::run_as_background_thread();
  EXPECT_EQ(policy_of_this_thread(), SCHED_OTHER);
}

}  // namespace
