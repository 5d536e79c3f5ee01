/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStepRunner_h
#define itkSMSMStepRunner_h

#include "itkProcessObject.h"

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace itk
{

/** \class SMSMStepRunner
 * \brief Runs the internal filters of a mini-pipeline filter, independent ones at the same time, with the
 * owner's progress and abort handled as ProgressAccumulator does for a sequential mini-pipeline.
 *
 * - Observe(filter, weight) counts the filter's progress with that weight in the owner's progress (the
 *   weights of all observed filters should sum to 1). Call it before the filter runs.
 * - Run(tasks, numberOfThreads) runs the tasks (each typically one filter's Update(), or a few in a row) on
 *   the calling thread and up to numberOfThreads - 1 more threads, taking the tasks in order as threads
 *   become free. It returns when every task has ended; the first exception in task order (a real error before
 *   an itk::ProcessAborted) is then rethrown. A task whose result does not depend on another's may share the
 *   run; numberOfThreads 1 runs the tasks one after the other on the calling thread.
 * - Run(tasks, numberOfThreads, prerequisites) does the same where prerequisites[i] (NoPrerequisite or the index
 *   of an earlier task) must end before task i starts: a free thread takes the first task not yet started whose
 *   prerequisite has ended, and waits when there is none yet. A step that uses another's output follows it this
 *   way without holding a thread for the pair: with a long and a short chain on two threads, the other
 *   thread takes the short chain's follow-up step instead of idling.
 *
 * The owner's ProgressEvent is only ever invoked on the thread that calls Run() (the thread that runs the
 * owner's GenerateData), whichever thread a step runs on: an observer of the owner (a progress bar, a Python
 * callback) sees events from that thread only, as with a sequential pipeline. Steps on other threads record
 * their progress; the calling thread reports it at its own steps' progress events and while it waits.
 *
 * Abort: when the owner's AbortGenerateData is on after a progress report (an observer set it), every step
 * running or still to run gets AbortGenerateDataOn() at its next progress event and stops with
 * itk::ProcessAborted. Each Run() starts from the owner's flag as it is then (a failed run does not stop the
 * next one). A step that throws makes the others stop as well (no work is wasted on a result that
 * is thrown away).
 *
 * The runner holds the observed filters and removes its observers when it is destroyed.
 *
 * Steps on other threads must not share pipeline objects (data objects with a source, or inputs whose
 * requested regions their filters set) with steps that run at the same time: give each its own view of a
 * shared image (Image::Graft() onto a new image).
 *
 * \ingroup StableMassSpringModels */
class SMSMStepRunner
{
public:
  explicit SMSMStepRunner(ProcessObject * owner);
  ~SMSMStepRunner();
  SMSMStepRunner(const SMSMStepRunner &) = delete;
  SMSMStepRunner &
  operator=(const SMSMStepRunner &) = delete;

  /** Counts the filter's progress (0..1) times weight in the owner's progress and passes the owner's abort
   * request on to it. */
  void
  Observe(ProcessObject * filter, float weight);

  /** Runs the tasks, independent ones at the same time on up to numberOfThreads threads (see the class
   * description); rethrows the first exception in task order after every task has ended. */
  void
  Run(const std::vector<std::function<void()>> & tasks, unsigned int numberOfThreads);

  /** No prerequisite (see Run()). */
  static constexpr std::size_t NoPrerequisite = static_cast<std::size_t>(-1);

  /** As Run(tasks, numberOfThreads), task i starting only after task prerequisites[i] has ended (see the class
   * description). prerequisites is empty (none) or has one entry per task, NoPrerequisite or the index of an
   * earlier task; anything else throws an itk::ExceptionObject before any task starts. */
  void
  Run(const std::vector<std::function<void()>> & tasks,
      unsigned int                               numberOfThreads,
      const std::vector<std::size_t> &           prerequisites);

private:
  /** Reports the owner's progress now (on the calling thread) and passes an abort request of the owner on to
   * the observed filters. */
  void
  Report();

  struct Slot
  {
    ProcessObject::Pointer filter;
    float                  weight;
    unsigned long          tag{ 0 };
    std::atomic<float>     progress{ 0.0f };
    Slot(ProcessObject * f, float w)
        : filter(f)
        , weight(w)
    {}
  };

  void
  OnProgress(Slot & slot);

  ProcessObject *                    m_Owner;
  std::thread::id                    m_OwnerThread;
  std::vector<std::unique_ptr<Slot>> m_Slots;
  std::atomic<bool>                  m_Abort{ false };
  std::mutex                         m_Mutex;
  std::condition_variable            m_Changed;
  bool                               m_Dirty{ false };
  float                              m_Reported{ 0.0f };
};

} // end namespace itk

#endif
