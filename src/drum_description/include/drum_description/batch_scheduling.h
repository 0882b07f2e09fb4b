// The simulation processes (drum_sim, trial_pipeline) run as batch jobs for the scheduler. Header-only: call it first
// in a node's main, before ros::init, so that the threads roscpp starts afterwards inherit it.
#pragma once

#include <sched.h>

#include <cstdio>
#include <string>

namespace drum_description
{

// SCHED_BATCH for the calling thread and every thread it starts after. roscpp's network thread, and in a pipeline the
// threads of the other nodelets, are woken for every message the simulator publishes; as batch threads they wait for
// the simulator's time slice to end and then take all that is queued, instead of preempting it once per message.
// Any user may ask for it; where it is refused (a seccomp profile), `who` says so on stderr and runs as it is.
inline void scheduleAsBatchJob(const char* who)
{
  const sched_param no_priority{};
  if (sched_setscheduler(0, SCHED_BATCH, &no_priority) != 0)
    std::perror((std::string(who) + ": SCHED_BATCH").c_str());
}

}  // namespace drum_description
