/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStepRunner.h"

#include "itkCommand.h"

#include <algorithm>
#include <exception>
#include <string>
#include <system_error>

namespace itk
{

SMSMStepRunner::SMSMStepRunner(ProcessObject * owner)
    : m_Owner(owner)
    , m_OwnerThread(std::this_thread::get_id())
{}

SMSMStepRunner::~SMSMStepRunner()
{
  for (const auto & slot : m_Slots)
  {
    slot->filter->RemoveObserver(slot->tag);
  }
}

void
SMSMStepRunner::Observe(ProcessObject * filter, float weight)
{
  m_Slots.push_back(std::make_unique<Slot>(filter, weight));
  Slot & slot = *m_Slots.back();
  slot.tag = filter->AddObserver(ProgressEvent(), [this, &slot](const EventObject &) { this->OnProgress(slot); });
}

void
SMSMStepRunner::OnProgress(Slot & slot)
{
  slot.progress.store(slot.filter->GetProgress());
  if (std::this_thread::get_id() == m_OwnerThread)
  {
    this->Report();
  }
  else
  {
    {
      std::lock_guard<std::mutex> lock(m_Mutex);
      m_Dirty = true;
    }
    m_Changed.notify_all();
  }
  if (m_Abort.load())
  {
    slot.filter->AbortGenerateDataOn();
  }
}

void
SMSMStepRunner::Report()
{
  float sum = 0.0f;
  for (const auto & slot : m_Slots)
  {
    sum += slot->weight * slot->progress.load();
  }
  // A step's progress restarts at 0 when it runs again; the owner's never goes back.
  m_Reported = std::clamp(std::max(sum, m_Reported), 0.0f, 1.0f);
  m_Owner->UpdateProgress(m_Reported);
  if (m_Owner->GetAbortGenerateData())
  {
    m_Abort.store(true);
  }
}

void
SMSMStepRunner::Run(const std::vector<std::function<void()>> & tasks, unsigned int numberOfThreads)
{
  this->Run(tasks, numberOfThreads, {});
}

void
SMSMStepRunner::Run(const std::vector<std::function<void()>> & tasks,
                    unsigned int                               numberOfThreads,
                    const std::vector<std::size_t> &           prerequisites)
{
  const std::size_t count = tasks.size();
  if (!prerequisites.empty() && prerequisites.size() != count)
  {
    itkGenericExceptionMacro("SMSMStepRunner::Run: " << prerequisites.size() << " prerequisites for " << count
                                                     << " tasks; give one per task (or none).");
  }
  for (std::size_t i = 0; i < prerequisites.size(); ++i)
  {
    if (prerequisites[i] != NoPrerequisite && prerequisites[i] >= i)
    {
      itkGenericExceptionMacro("SMSMStepRunner::Run: task " << i << " waits for task " << prerequisites[i]
                                                            << "; a prerequisite must be an earlier task.");
    }
  }
  // A failed earlier run left the flag on; the owner's own request still counts.
  m_Abort.store(m_Owner->GetAbortGenerateData());
  std::vector<std::exception_ptr> errors(count);
  std::vector<char>               aborted(count, 0);
  std::vector<char>               started(count, 0); // guarded by m_Mutex, as are the next three
  std::vector<char>               finished(count, 0);
  std::size_t                     firstOpen = 0; // the first task not started
  std::size_t                     ended = 0;
  // Reports the progress of the steps on other threads (on this thread). An exception from an observer of the
  // owner stops the steps; it is rethrown once every thread has ended.
  std::exception_ptr observerError;
  const auto         relay = [&]() {
    if (!observerError)
    {
      try
      {
        this->Report();
      }
      catch (...)
      {
        observerError = std::current_exception();
        m_Abort.store(true);
      }
    }
  };
  // The next task to run (the first not started whose prerequisite has ended), or count when every task has
  // started; waits while the tasks left all wait for running ones (relaying progress on the calling thread).
  const auto take = [&]() {
    const bool                   onOwnerThread = std::this_thread::get_id() == m_OwnerThread;
    std::unique_lock<std::mutex> lock(m_Mutex);
    for (;;)
    {
      while (firstOpen < count && started[firstOpen])
      {
        ++firstOpen;
      }
      if (firstOpen == count)
      {
        return count;
      }
      for (std::size_t i = firstOpen; i < count; ++i)
      {
        if (!started[i] && (prerequisites.empty() || prerequisites[i] == NoPrerequisite || finished[prerequisites[i]]))
        {
          started[i] = 1;
          return i;
        }
      }
      if (onOwnerThread && m_Dirty)
      {
        m_Dirty = false;
        lock.unlock();
        relay();
        lock.lock();
        continue;
      }
      m_Changed.wait(lock);
    }
  };
  const auto work = [&]() {
    for (std::size_t i = take(); i < count; i = take())
    {
      try
      {
        if (m_Abort.load())
        {
          // Another step failed or the owner was aborted: this one is not started.
          ProcessAborted e(__FILE__, __LINE__);
          e.SetDescription(std::string(m_Owner->GetNameOfClass()) + ": aborted before step " + std::to_string(i + 1) +
                           " of " + std::to_string(count) + " started.");
          throw e;
        }
        tasks[i]();
      }
      catch (const ProcessAborted &)
      {
        errors[i] = std::current_exception();
        aborted[i] = 1;
        m_Abort.store(true);
      }
      catch (...)
      {
        errors[i] = std::current_exception();
        m_Abort.store(true);
      }
      {
        std::lock_guard<std::mutex> lock(m_Mutex);
        finished[i] = 1;
        ++ended;
        m_Dirty = true;
      }
      m_Changed.notify_all();
    }
  };

  const unsigned int threads = static_cast<unsigned int>(std::min<std::size_t>(std::max(1u, numberOfThreads), count));
  std::vector<std::thread> helpers;
  for (unsigned int t = 1; t < threads; ++t)
  {
    try
    {
      helpers.emplace_back(work);
    }
    catch (const std::system_error &)
    {
      break; // No more threads to be had: the threads there are take the remaining steps.
    }
  }
  work();
  // Relay the other threads' progress until they have ended.
  for (;;)
  {
    std::unique_lock<std::mutex> lock(m_Mutex);
    m_Changed.wait(lock, [&]() { return m_Dirty || ended == count; });
    m_Dirty = false;
    const bool done = ended == count;
    lock.unlock();
    relay();
    if (done)
    {
      break;
    }
  }
  for (std::thread & helper : helpers)
  {
    helper.join();
  }
  if (observerError)
  {
    std::rethrow_exception(observerError);
  }
  for (std::size_t i = 0; i < count; ++i)
  {
    if (errors[i] && !aborted[i])
    {
      std::rethrow_exception(errors[i]);
    }
  }
  for (std::size_t i = 0; i < count; ++i)
  {
    if (errors[i])
    {
      std::rethrow_exception(errors[i]);
    }
  }
}

} // end namespace itk
