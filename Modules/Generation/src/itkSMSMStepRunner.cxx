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
  // A failed earlier run left the flag on; the owner's own request still counts.
  m_Abort.store(m_Owner->GetAbortGenerateData());
  const std::size_t               count = tasks.size();
  std::vector<std::exception_ptr> errors(count);
  std::vector<char>               aborted(count, 0);
  std::atomic<std::size_t>        next{ 0 };
  std::size_t                     ended = 0; // guarded by m_Mutex
  const auto                      work = [&]() {
    for (std::size_t i = next++; i < count; i = next++)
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
  // Relay the other threads' progress until they have ended. An exception from an observer of the owner (in
  // Report) stops the steps; it is rethrown once every thread has ended.
  std::exception_ptr observerError;
  for (;;)
  {
    std::unique_lock<std::mutex> lock(m_Mutex);
    m_Changed.wait(lock, [&]() { return m_Dirty || ended == count; });
    m_Dirty = false;
    const bool done = ended == count;
    lock.unlock();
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
