#pragma once
// Background threads (the node prefetcher, the status server, the service notifier, the
// progress line) never compete with the runtime's own: a drive runs under SCHED_FIFO (the
// unit's CPUSchedulingPolicy=fifo, or `chrt`), which every thread it starts inherits, so each
// background thread drops itself back to the normal policy first. Dropping needs no privilege;
// without SCHED_FIFO it changes nothing.
#include <pthread.h>
#include <sched.h>

namespace tnr::loc {

inline void run_as_background_thread() noexcept {
  int policy = SCHED_OTHER;
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), &policy, &p) != 0 || policy == SCHED_OTHER) return;
  p.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

}  // namespace tnr::loc
